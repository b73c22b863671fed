// pntfuse validate: parse, resolve plugins and files, check; run nothing.
#include "command.hpp"

#include <pntfuse/runtime/run_plan.hpp>
#include <pntfuse/runtime/scenario.hpp>
#include <pntfuse/runtime/study.hpp>
#include <pntfuse/runtime/trajectory.hpp>

#include <algorithm>
#include <cstdio>

namespace pntfuse::cli {

namespace {

// Everything `run` checks before computing, for one scenario file; prints its "ok:" line.
void validate_one(const std::string& file, const ParsedArgs& args, const Host& host) {
  if (runtime::is_study_file(file)) {
    const runtime::Study study = runtime::load_study(file, args.all("--set"));
    const runtime::StudySummary summary = runtime::validate_study(study, host.logger);
    std::printf("ok: study %s: %zu cases, %zu search and sensitivity evaluations to start with\n", study.name.c_str(),
                summary.cases, summary.evaluations);
    std::fflush(stdout);
    return;
  }
  runtime::Scenario scenario = runtime::load_scenario(file, args.all("--set"));
  runtime::check_input_files(scenario);
  if (scenario.trajectory.duration_s) runtime::check_scenario_sizes(scenario, *scenario.trajectory.duration_s);
  runtime::PluginLoader loader(host.logger);
  const runtime::ResolvedScenario resolved = runtime::resolve_scenario(std::move(scenario), loader, host.logger);
  runtime::log_scenario(resolved, host.logger);

  const runtime::Scenario& s = resolved.scenario;
  const runtime::Trajectory truth = runtime::Trajectory::load_csv(s.trajectory.file, s.trajectory.columns, s.trajectory.smoothing);
  // The checks `run` makes before computing anything (sizes included), and nothing more.
  const runtime::RunPlan plan = runtime::plan_run(resolved, truth);
  runtime::warn_about_plan(plan, host.logger);
  std::printf("ok: %s (%s), %zu blocks, %zu measurements, %d states\n", s.name.c_str(), runtime::to_string(s.mode),
              resolved.state_blocks.size(), resolved.measurements.size(), plan.layout->num_states());
  std::fflush(stdout);
}

// Each file on its own: one "ok:" or "error:" line per file; the worst exit code of them all.
int validate(const std::vector<std::string>& argv) {
  const ParsedArgs args = parse_args(argv, {{"--set", "", true}});
  if (args.positional.empty()) throw UsageError("missing scenario file");
  Host host(args);
  int worst = 0;
  for (const std::string& file : args.positional) {
    try {
      validate_one(file, args, host);
    } catch (...) {
      worst = std::max(worst, print_current_error());
    }
  }
  return worst;
}

}  // namespace

PNTFUSE_COMMAND("validate", "validate SCENARIO.yaml|STUDY.yaml ... [--set key.path=value ...] [-v|-q]",
                "check each scenario (plugins, files) or every case of each study; run nothing",
                "  --set K=V         override a scenario key before reading it (repeatable), e.g.\n"
                "                    --set measurements[1].sigma=0.1 --set fusion.strategy=ukf\n",
                validate, 20)

}  // namespace pntfuse::cli
