// pntfuse run: resolve the scenario and run its mode into the output directory.
#include "command.hpp"
#include "sigint.hpp"

#include <pntfuse/runtime/modes.hpp>
#include <pntfuse/runtime/output.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <cstdio>
#include <ctime>
#include <optional>

namespace pntfuse::cli {

namespace {

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

int run(const std::vector<std::string>& argv) {
  const std::string started_utc = utc_now_iso8601();
  const ParsedArgs args =
      parse_args(argv, {{"-o", "--output", true}, {"--set", "", true}, {"-j", "--jobs", true}, {"--force", "", false}});
  const std::string file = one_positional(args, "scenario file");
  Host host(args);
  const int jobs = args.last("-j") ? non_negative_int("-j", *args.last("-j")) : -1;  // -1: not given
  const auto output_option = args.values.count("-o") ? std::optional(args.values.at("-o").back()) : std::nullopt;
  if (output_option && output_option->empty())
    throw UsageError("option -o expects an output directory, got an empty string");

  runtime::Scenario scenario = runtime::load_scenario(file, args.all("--set"));
  runtime::check_input_files(scenario);
  if (scenario.trajectory.duration_s)  // sizes from the scenario alone; plan_run checks again with the truth
    runtime::check_scenario_sizes(scenario, *scenario.trajectory.duration_s);
  runtime::PluginLoader loader(host.logger);
  const runtime::ResolvedScenario resolved = runtime::resolve_scenario(std::move(scenario), loader, host.logger);
  runtime::log_scenario(resolved, host.logger);

  runtime::RunOptions options;
  // -o is relative to the working directory; output.dir (default out/<name>) to the scenario.
  options.output_dir = output_option ? std::filesystem::path(*output_option) : resolved.scenario.output.dir;
  options.threads = jobs >= 0 ? jobs : resolved.scenario.monte_carlo.threads;
  options.progress = host.level != LogLevel::error;
  options.logger = &host.logger;
  options.stop = &SigintGuard::interrupted();
  options.provenance.command_line = {"pntfuse", "run"};
  options.provenance.command_line.insert(options.provenance.command_line.end(), argv.begin(), argv.end());
  options.provenance.working_dir = std::filesystem::current_path();
  options.provenance.overrides = args.all("--set");
  options.provenance.start_time_utc = started_utc;
  // The output location is bad input found before any computation, not a late I/O failure.
  const auto out_dir = open_output_transaction(options.output_dir, args.has("--force"), output_option.has_value(),
                                               [&](const std::string& why) {
                                                 runtime::fail_at_output_dir(resolved.scenario, why);
                                               });
  runtime::RunOptions staged = options;
  staged.output_dir = out_dir->staging();
  const SigintGuard guard;
  try {
    runtime::run_scenario(resolved, staged);
  } catch (const std::exception& e) {
    if (!SigintGuard::interrupted().load()) throw;
    std::fflush(stdout);
    std::fprintf(stderr, "error: interrupted: %s\n", e.what());
    return kInterrupted;
  }
  out_dir->commit(SigintGuard::interrupted().load());
  if (SigintGuard::interrupted().load()) {
    host.logger.warn("interrupted (SIGINT): outputs written to " + options.output_dir.string() +
                     " describe the part that was computed");
    return kInterrupted;
  }
  host.logger.info("results in " + options.output_dir.string());
  return 0;
}

}  // namespace

PNTFUSE_COMMAND("run", "run SCENARIO.yaml [-o OUTDIR] [--force] [--set key.path=value ...] [-j N] [-v|-q]",
                "run the scenario (covariance analysis or Monte Carlo) and write its outputs",
                "  -o, --output DIR  output directory (default: output.dir of the scenario,\n"
                "                    else out/<name> beside the scenario file)\n"
                "  --force           write into a non-empty directory pntfuse did not write\n"
                "                    (its pntfuse output names are replaced, the rest kept)\n"
                "  --set K=V         override a scenario key before reading it (repeatable), e.g.\n"
                "                    --set measurements[1].sigma=0.1 --set fusion.strategy=ukf\n"
                "  -j, --jobs N      Monte Carlo threads (0: all cores; default monte_carlo.threads)\n",
                run, 10)

}  // namespace pntfuse::cli
