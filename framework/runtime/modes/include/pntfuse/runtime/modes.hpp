#pragma once
// Run modes: covariance analysis and Monte Carlo, on a resolved scenario.
#include <pntfuse/logging.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <atomic>
#include <filesystem>

namespace pntfuse::runtime {

struct RunOptions {
  std::filesystem::path output_dir;  // already resolved (-o or output.dir)
  int threads = 0;                   // Monte Carlo threads, 0 = all cores
  bool progress = true;              // progress indicator on stderr
  const Logger* logger = nullptr;
  // When set (e.g. by the host's SIGINT handler), Monte Carlo starts no new runs and writes the
  // statistics of the runs completed so far.
  const std::atomic<bool>* stop = nullptr;
};

// Runs the scenario's mode and writes its outputs atomically into options.output_dir.
// Throws ConfigError for bad input (exit 2) and std::runtime_error for runtime failures (exit 1).
void run_scenario(const ResolvedScenario& scenario, const RunOptions& options);

}  // namespace pntfuse::runtime
