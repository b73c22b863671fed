#include <pntfuse/runtime/covariance_mode.hpp>
#include <pntfuse/runtime/error_budget.hpp>
#include <pntfuse/runtime/schedule.hpp>

#include <cmath>
#include <optional>

namespace pntfuse::runtime {

RunSpan run_span(const Scenario& scenario, const Trajectory& truth) {
  RunSpan span;
  span.file_t0_s = truth.start_time_s();
  span.t_start_s = span.file_t0_s + scenario.trajectory.start_s.value_or(0.0);
  span.t_end_s = truth.end_time_s();
  if (scenario.trajectory.duration_s)
    span.t_end_s = std::min(span.t_end_s, span.t_start_s + *scenario.trajectory.duration_s);
  if (!(span.t_start_s < span.t_end_s))
    throw ConfigError(scenario.file.string(), "trajectory.start",
                      "the run is empty: start " + std::to_string(span.t_start_s - span.file_t0_s) +
                          " s is not before the end of the truth (" +
                          std::to_string(truth.end_time_s() - span.file_t0_s) + " s into the file)");
  return span;
}

namespace {

std::vector<std::shared_ptr<const StateBlock>> const_blocks(const ResolvedScenario& s) {
  return {s.state_blocks.begin(), s.state_blocks.end()};
}
std::vector<std::shared_ptr<const MeasurementProcessor>> const_processors(const ResolvedScenario& s) {
  return {s.measurements.begin(), s.measurements.end()};
}

}  // namespace

CovarianceResult run_covariance_analysis(const ResolvedScenario& scenario, const Trajectory& truth,
                                         bool error_budget) {
  const Scenario& options = scenario.scenario;
  const RunSpan span = run_span(options, truth);
  const std::vector<TimelineEvent> timeline =
      build_timeline(options, span.file_t0_s, span.t_start_s, span.t_end_s);

  FusionEngine engine(const_blocks(scenario), const_processors(scenario), scenario.clone_strategy());
  const Eigen::Index n = engine.num_states();

  std::optional<ErrorBudget> budget;
  if (error_budget) {
    std::vector<std::string> sensor_labels;
    for (const MeasurementEntry& m : options.measurements) sensor_labels.push_back(m.label);
    budget.emplace(engine.initial_covariance_terms(), sensor_labels);
  }

  CovarianceResult result;
  result.state_names = engine.state_names();
  result.counts.resize(options.measurements.size());
  long num_epochs = 0;
  for (const TimelineEvent& e : timeline) num_epochs += e.epoch ? 1 : 0;
  result.t_s.reserve(num_epochs);
  result.sigma.resize(num_epochs, n);
  std::vector<std::vector<Eigen::VectorXd>> budget_rows;

  const Measurement no_mean_measurement;
  double t = span.t_start_s;
  for (const TimelineEvent& event : timeline) {
    if (event.t_s > t) {
      // Linearized about the truth at mid-interval (see docs/covariance-mode.md).
      const NavSolution reference = truth.at(0.5 * (t + event.t_s));
      const DiscreteDynamics& joint = engine.propagate(reference, t, event.t_s, budget.has_value());
      if (budget) budget->propagate(joint);
      t = event.t_s;
    }
    if (!event.measurements.empty()) {
      const NavSolution reference = truth.at(event.t_s);
      for (std::size_t i : event.measurements) {
        Measurement m = no_mean_measurement;
        m.t_s = event.t_s;
        const std::optional<FusionEngine::Update> update = engine.update(i, m, reference);
        if (!update) {
          ++result.counts[i].skipped;
          continue;
        }
        ++result.counts[i].applied;
        if (budget) budget->update(i, update->joint_model, update->result);
      }
    }
    if (event.epoch) {
      const Eigen::Index row = static_cast<Eigen::Index>(result.t_s.size());
      result.t_s.push_back(event.t_s);
      const Eigen::VectorXd variance = engine.strategy().covariance().diagonal();
      if (!variance.allFinite() || (variance.array() < -1e-12 * (1.0 + variance.array().abs())).any())
        throw std::runtime_error("numerical breakdown at t = " + std::to_string(event.t_s) +
                                 " s: the covariance has non-finite or negative variances");
      result.sigma.row(row) = variance.cwiseMax(0.0).cwiseSqrt().transpose();
      if (budget) {
        if (budget_rows.empty()) budget_rows.resize(budget->num_sources());
        budget_rows.resize(budget->num_sources());
        for (std::size_t s = 0; s < budget->num_sources(); ++s) {
          budget_rows[s].resize(result.t_s.size() - 1, Eigen::VectorXd::Zero(n));
          budget_rows[s].push_back(budget->covariance(s).diagonal());
        }
      }
    }
  }
  result.final_covariance = engine.strategy().covariance();
  if (budget) {
    result.budget_sources = budget->source_names();
    for (const auto& rows : budget_rows) {
      Eigen::MatrixXd v(static_cast<Eigen::Index>(rows.size()), n);
      for (std::size_t r = 0; r < rows.size(); ++r) v.row(static_cast<Eigen::Index>(r)) = rows[r].transpose();
      result.budget_variance.push_back(std::move(v));
    }
  }
  return result;
}

}  // namespace pntfuse::runtime
