// pntfuse run: resolve the scenario and run its mode into the output directory.
#include "command.hpp"

#include <pntfuse/runtime/modes.hpp>
#include <pntfuse/runtime/output.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <optional>

namespace pntfuse::cli {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }

// Exit code of a run stopped by SIGINT (128 + SIGINT, the shell convention), outputs written.
constexpr int kInterrupted = 130;

// While alive, SIGINT asks the run to stop (Monte Carlo writes the runs completed so far)
// instead of killing the process; a second SIGINT kills it (SA_RESETHAND). The previous
// handler is restored afterwards.
class SigintGuard {
 public:
  SigintGuard() {
    g_interrupted.store(false);
    struct sigaction action {};
    action.sa_handler = on_sigint;
    action.sa_flags = SA_RESETHAND;
    sigemptyset(&action.sa_mask);
    installed_ = sigaction(SIGINT, &action, &previous_) == 0;
  }
  ~SigintGuard() {
    if (installed_) sigaction(SIGINT, &previous_, nullptr);
  }
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;

 private:
  struct sigaction previous_ {};
  bool installed_ = false;
};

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
  options.stop = &g_interrupted;
  options.provenance.command_line = {"pntfuse", "run"};
  options.provenance.command_line.insert(options.provenance.command_line.end(), argv.begin(), argv.end());
  options.provenance.working_dir = std::filesystem::current_path();
  options.provenance.overrides = args.all("--set");
  options.provenance.start_time_utc = started_utc;
  // The output location is bad input found before any computation, not a late I/O failure.
  std::optional<runtime::OutputTransaction> out_dir;
  try {
    out_dir.emplace(options.output_dir, args.has("--force"));
  } catch (const runtime::OutputPathError& e) {
    if (output_option) throw UsageError(std::string("option -o: ") + e.what());
    runtime::fail_at_output_dir(resolved.scenario, e.what());
  }
  runtime::RunOptions staged = options;
  staged.output_dir = out_dir->staging();
  const SigintGuard guard;
  try {
    runtime::run_scenario(resolved, staged);
  } catch (const std::exception& e) {
    if (!g_interrupted.load()) throw;
    std::fflush(stdout);
    std::fprintf(stderr, "error: interrupted: %s\n", e.what());
    return kInterrupted;
  }
  out_dir->commit(g_interrupted.load());
  if (g_interrupted.load()) {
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
