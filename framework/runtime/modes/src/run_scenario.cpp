#include <pntfuse/runtime/covariance_mode.hpp>
#include <pntfuse/runtime/modes.hpp>
#include <pntfuse/runtime/monte_carlo_mode.hpp>
#include <pntfuse/runtime/report.hpp>

#include <chrono>

namespace pntfuse::runtime {

void run_scenario(const ResolvedScenario& scenario, const RunOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const Scenario& s = scenario.scenario;
  const Trajectory truth = Trajectory::load_csv(s.trajectory.file, s.trajectory.columns, s.trajectory.smoothing);
  const RunPlan plan = plan_run(scenario, truth);
  warn_about_plan(plan, options.logger ? *options.logger : null_logger());
  switch (s.mode) {
    case Mode::covariance:
      write_covariance_outputs(plan, run_covariance_analysis(plan, truth, s.error_budget), options, started);
      break;
    case Mode::monte_carlo:
      run_monte_carlo_mode(plan, truth, options, started);
      break;
  }
  PlotOptions plots;
  plots.enabled = s.output.plots;
  plots.format = parse_plot_format(s.output.plot_format);
  plot_run_if_enabled(options.output_dir, plots, options.logger ? *options.logger : null_logger());
}

}  // namespace pntfuse::runtime
