#pragma once
// Covariance-analysis mode: the error covariance of the whole run along the truth, no mean.
// See docs/covariance-mode.md.
#include <pntfuse/runtime/derived_quantities.hpp>
#include <pntfuse/runtime/modes.hpp>
#include <pntfuse/runtime/run_plan.hpp>
#include <pntfuse/runtime/trajectory.hpp>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace pntfuse::runtime {

// In-memory result of a covariance run (what the outputs are written from).
struct CovarianceResult {
  std::vector<std::string> state_names;   // "<label>.<state>"
  std::vector<double> t_s;                // one per propagation epoch
  Eigen::MatrixXd sigma;                  // epochs x N, posterior 1-σ after the updates at t
  // With a `truth:` section (docs/truth-vs-design.md) `sigma` is the actual σ of the filter's
  // estimation error in the world, `filter_sigma` the σ the filter claims (its own recursion),
  // and the truth-only states' σ are kept apart; without one these are empty.
  Eigen::MatrixXd filter_sigma;           // epochs x N
  std::vector<std::string> truth_only_names;
  Eigen::MatrixXd truth_only_sigma;       // epochs x (truth-only states)
  std::vector<SensorCounts> counts;       // per measurement, scenario order
  // Error budget (empty unless requested): per source, epochs x N variance contributions (of the
  // actual covariance, by the world's sources, with a `truth:` section).
  std::vector<std::string> budget_sources;
  std::vector<Eigen::MatrixXd> budget_variance;
  Eigen::MatrixXd final_covariance;       // N x N at the last epoch
  HorizontalCovariance horizontal;        // N/E cross terms per epoch, for along/cross track
  Eigen::MatrixXd smoothed_sigma;         // epochs x N, RTS-smoothed 1-σ (empty unless fusion.smoother: rts)
};

// Sees each epoch's time and the filter's covariance P (N x N) after the epoch's updates.
using CovarianceObserver = std::function<void(double t_s, const Eigen::MatrixXd& P)>;

// Where the error budget's per-source recursions run: on a thread of their own beside the
// filter (a single run on an otherwise idle machine), or on the caller's (a study, which runs
// its cases in parallel already). The numbers are the same.
enum class BudgetThread { own, caller };

// Runs the covariance analysis (no I/O). `error_budget` turns the per-source recursion on.
CovarianceResult run_covariance_analysis(const RunPlan& plan, const Trajectory& truth, bool error_budget,
                                         const CovarianceObserver& observer = {},
                                         BudgetThread budget_thread = BudgetThread::own);
// The same after plan_run(scenario, truth).
CovarianceResult run_covariance_analysis(const ResolvedScenario& scenario, const Trajectory& truth,
                                         bool error_budget);

// covariance.csv, covariance_smoothed.csv (with a smoother), error_budget.csv and error_budget/
// (when the result has a budget), summary.json.
void write_covariance_outputs(const RunPlan& plan, const CovarianceResult& result, const RunOptions& options,
                              std::chrono::steady_clock::time_point started);

}  // namespace pntfuse::runtime
