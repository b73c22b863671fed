#pragma once
// Writers of the output files (docs/cli.md "Outputs") shared by both modes (all atomic: temp
// name + rename).
#include <pntfuse/runtime/columns.hpp>
#include <pntfuse/runtime/covariance_mode.hpp>
#include <pntfuse/runtime/output.hpp>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace pntfuse::runtime {

// covariance.csv: t, then the 1-σ of every state.
void write_sigma_csv(const std::filesystem::path& file, const std::vector<std::string>& state_names,
                     const std::vector<double>& t_s, const Eigen::MatrixXd& sigma);

// error_budget.csv (per source and state: final and peak variance and share) and
// error_budget/<source>.csv (the source's 1-σ contribution per epoch, covariance.csv layout).
// "Peak" is taken at the epoch where the state's total variance is largest.
void write_error_budget(const std::filesystem::path& dir, const CovarianceResult& result);

// summary.json. `mode_fields` adds mode-specific members to the top-level object.
struct SummaryInputs {
  const ResolvedScenario* scenario = nullptr;
  std::vector<std::string> state_names;
  Eigen::VectorXd final_sigma;
  Eigen::VectorXd max_sigma;
  long epochs = 0;
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  std::vector<SensorCounts> counts;
  double wall_time_s = 0.0;
  std::function<void(JsonWriter&)> mode_fields;
  const RunOptions* run = nullptr;  // for "provenance": the host's part of it

  // Everything but counts and mode_fields, from the σ table (epochs x N) written as covariance.csv
  // or filter_sigma.csv; wall time since `started`.
  SummaryInputs(const ResolvedScenario& scenario, const std::vector<std::string>& state_names,
                const std::vector<double>& t_s, const Eigen::MatrixXd& sigma,
                std::chrono::steady_clock::time_point started);
};
void write_summary(const std::filesystem::path& file, const SummaryInputs& in);

}  // namespace pntfuse::runtime
