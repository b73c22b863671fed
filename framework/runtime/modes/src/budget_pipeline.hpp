#pragma once
// The error budget of a covariance run on a second thread (docs/covariance-mode.md "Error
// budget"). The filter's thread hands each epoch's joint dynamics and updates, copied into a ring
// of reused records, to a worker that runs the per-source recursions (ErrorBudget) and records
// their variances. The worker applies the same operations in the same order as one thread would,
// so the numbers are the same; the two threads share only the ring.
#include <pntfuse/runtime/error_budget.hpp>

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace pntfuse::runtime {

class BudgetPipeline {
 public:
  // `record(row)` runs on the worker after the operations of epoch `row` (it may read `budget`).
  BudgetPipeline(ErrorBudget& budget, std::function<void(Eigen::Index row)> record);
  ~BudgetPipeline();  // abandons what is queued and joins (after an error on the filter's thread)
  BudgetPipeline(const BudgetPipeline&) = delete;
  BudgetPipeline& operator=(const BudgetPipeline&) = delete;

  // Filter's thread. Each rethrows an error of the worker.
  void propagate(const DiscreteDynamics& joint);  // Φ and the Qd terms
  void update(std::size_t sensor, const MeasurementModel& model, const UpdateResult& result);  // H, R, K
  void epoch(Eigen::Index row);
  // Applies what is queued, then returns (rethrowing the worker's error, if any).
  void finish();

 private:
  struct Operation {
    bool propagation = false;
    DiscreteDynamics dynamics;
    std::size_t sensor = 0;
    MeasurementModel model;
    UpdateResult result;
  };
  struct Record {
    std::vector<Operation> operations;  // slots kept, reused: [0, count) are this record's
    std::size_t count = 0;
    Eigen::Index row = -1;  // -1: no epoch (operations after the last one)
  };
  static constexpr std::size_t kCapacity = 32;  // records in flight

  Record& open_record();  // the record being filled (waits for a free slot)
  Operation& next_operation();
  void publish();
  void work();
  void rethrow_worker_error();

  ErrorBudget& budget_;
  std::function<void(Eigen::Index)> record_;
  std::vector<Record> ring_;
  std::size_t head_ = 0, tail_ = 0;  // records published / applied (ring index: modulo kCapacity)
  bool open_ = false;                // the filter's thread is filling ring_[head_]
  bool done_ = false, abandon_ = false;
  bool producer_waiting_ = false, worker_waiting_ = false;  // asleep on changed_
  std::exception_ptr error_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::thread worker_;
};

}  // namespace pntfuse::runtime
