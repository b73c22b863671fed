// The Monte Carlo ensemble: runs on a thread pool, reduced in run order.
#include <pntfuse/runtime/progress.hpp>

#include "monte_carlo_run.hpp"
#include "monte_carlo_statistics.hpp"

#include <algorithm>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

namespace pntfuse::runtime {

MonteCarloResult run_monte_carlo(const RunPlan& run_plan, const Trajectory& truth,
                                 const MonteCarloSettings& settings) {
  const monte_carlo::Plan plan = monte_carlo::make_plan(run_plan, truth);
  const long runs = run_plan.scenario->scenario.monte_carlo.runs;
  int threads = settings.threads > 0 ? settings.threads
                                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<long>(threads, runs));

  monte_carlo::Accumulator acc;
  std::mutex mutex;
  std::map<long, MonteCarloRunTrace> pending;  // finished, waiting for their predecessors
  std::atomic<long> next_run{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  Progress progress(static_cast<std::size_t>(runs), "monte carlo", settings.progress);

  auto worker = [&] {
    for (;;) {
      if (failed.load() || (settings.stop && settings.stop->load())) return;
      const long r = next_run.fetch_add(1);
      if (r >= runs) return;
      try {
        MonteCarloRunTrace trace = monte_carlo::simulate_run(plan, r);
        if (settings.on_run) settings.on_run(trace);
        std::lock_guard<std::mutex> lock(mutex);
        pending.emplace(r, std::move(trace));
        while (!pending.empty() && pending.begin()->first == acc.runs_added()) {
          acc.add(pending.begin()->second);
          pending.erase(pending.begin());
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed.store(true);
        return;
      }
      progress.advance();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
  progress.finish();
  if (error) std::rethrow_exception(error);

  MonteCarloResult result;
  result.state_names = run_plan.layout->state_names();
  result.t_s = run_plan.epoch_times_s;
  result.runs_requested = runs;
  result.threads = threads;
  acc.finish(result);
  return result;
}

MonteCarloResult run_monte_carlo(const ResolvedScenario& scenario, const Trajectory& truth,
                                 const MonteCarloSettings& settings) {
  return run_monte_carlo(plan_run(scenario, truth), truth, settings);
}

}  // namespace pntfuse::runtime
