#include "budget_pipeline.hpp"

#include <utility>

namespace pntfuse::runtime {

BudgetPipeline::BudgetPipeline(ErrorBudget& budget, std::function<void(Eigen::Index)> record)
    : budget_(budget), record_(std::move(record)), ring_(kCapacity) {
  worker_ = std::thread([this] { work(); });
}

BudgetPipeline::~BudgetPipeline() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = abandon_ = true;
  }
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void BudgetPipeline::rethrow_worker_error() {
  if (error_) std::rethrow_exception(error_);
}

BudgetPipeline::Record& BudgetPipeline::open_record() {
  Record& r = ring_[head_ % kCapacity];
  if (open_) return r;
  // A free slot: the worker has applied the record kCapacity before it. When the ring is full
  // the filter's thread sleeps until it is half empty (one wake-up per kCapacity/2 records, not
  // one per record).
  std::unique_lock<std::mutex> lock(mutex_);
  if (head_ - tail_ == kCapacity && !error_) {
    producer_waiting_ = true;
    changed_.wait(lock, [&] { return head_ - tail_ <= kCapacity / 2 || error_; });
    producer_waiting_ = false;
  }
  rethrow_worker_error();
  r.count = 0;
  r.row = -1;
  open_ = true;
  return r;
}

BudgetPipeline::Operation& BudgetPipeline::next_operation() {
  Record& r = open_record();
  if (r.count == r.operations.size()) r.operations.emplace_back();
  return r.operations[r.count++];
}

void BudgetPipeline::propagate(const DiscreteDynamics& joint) {
  Operation& op = next_operation();
  op.propagation = true;
  op.dynamics.Phi = joint.Phi;
  op.dynamics.Qd_terms.resize(joint.Qd_terms.size());
  for (std::size_t i = 0; i < joint.Qd_terms.size(); ++i) {
    op.dynamics.Qd_terms[i].source = joint.Qd_terms[i].source;
    op.dynamics.Qd_terms[i].Q = joint.Qd_terms[i].Q;
  }
}

void BudgetPipeline::update(std::size_t sensor, const MeasurementModel& model, const UpdateResult& result) {
  Operation& op = next_operation();
  op.propagation = false;
  op.sensor = sensor;
  op.model.H = model.H;
  op.model.R = model.R;
  op.result.K = result.K;
}

void BudgetPipeline::epoch(Eigen::Index row) {
  open_record().row = row;
  publish();
}

void BudgetPipeline::publish() {
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++head_;
    open_ = false;
    wake = worker_waiting_;
  }
  if (wake) changed_.notify_all();
}

void BudgetPipeline::finish() {
  if (open_) publish();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
  worker_.join();  // the worker returns once it has applied every record (or failed)
  rethrow_worker_error();
}

void BudgetPipeline::work() {
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (tail_ == head_ && !done_) {
      worker_waiting_ = true;
      changed_.wait(lock, [&] { return tail_ < head_ || done_; });
      worker_waiting_ = false;
    }
    if (abandon_ || tail_ == head_) return;
    const Record& r = ring_[tail_ % kCapacity];
    lock.unlock();
    try {
      for (std::size_t i = 0; i < r.count; ++i) {
        const Operation& op = r.operations[i];
        if (op.propagation) {
          budget_.propagate(op.dynamics);
        } else {
          budget_.update(op.sensor, op.model, op.result);
        }
      }
      if (r.row >= 0) record_(r.row);
    } catch (...) {
      lock.lock();
      error_ = std::current_exception();
      changed_.notify_all();
      return;
    }
    lock.lock();
    ++tail_;
    if (producer_waiting_ && head_ - tail_ <= kCapacity / 2) changed_.notify_all();
  }
}

}  // namespace pntfuse::runtime
