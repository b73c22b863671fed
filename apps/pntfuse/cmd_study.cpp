// pntfuse study: every case of a trade study (docs/studies.md) into one output directory.
#include "command.hpp"
#include "sigint.hpp"

#include <pntfuse/runtime/output.hpp>
#include <pntfuse/runtime/study.hpp>

#include <cstdio>
#include <thread>

namespace pntfuse::cli {

namespace {

int study(const std::vector<std::string>& argv) {
  const ParsedArgs args = parse_args(argv, {{"-o", "--output", true}, {"--set", "", true}, {"-j", "--jobs", true}});
  const std::string file = one_positional(args, "study file");
  Host host(args);
  const auto output_option = args.last("-o");
  if (output_option && output_option->empty()) throw UsageError("option -o expects an output directory, got an empty string");
  const int jobs = args.last("-j") ? non_negative_int("-j", *args.last("-j")) : 0;

  const runtime::Study spec = runtime::load_study(file, args.all("--set"));
  runtime::StudyOptions options;
  options.output_dir = output_option ? std::filesystem::path(*output_option) : spec.output_dir;
  options.jobs = jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  options.progress = host.level != LogLevel::error;
  options.logger = &host.logger;
  options.stop = &SigintGuard::interrupted();
  const auto out_dir = open_output_dir(options.output_dir, output_option.has_value(), [&](const std::string& why) {
    throw ConfigError(spec.output_location, spec.output_key, why);
  });
  const SigintGuard guard;
  const runtime::StudySummary summary = runtime::run_study(spec, options);
  out_dir->keep();
  std::printf("study %s: %zu cases (%zu run, %zu reused, %zu failed, %zu not run); results in %s\n", spec.name.c_str(),
              summary.cases, summary.ran, summary.reused, summary.failed, summary.not_run, options.output_dir.c_str());
  if (SigintGuard::interrupted().load()) {
    host.logger.warn("interrupted (SIGINT): the study is partial; finished cases are kept and not rerun next time");
    return kInterrupted;
  }
  if (summary.failed > 0) {
    host.logger.error(std::to_string(summary.failed) + " of " + std::to_string(summary.cases) +
                      " cases failed; their errors are in study.csv");
    return 1;
  }
  return 0;
}

}  // namespace

PNTFUSE_COMMAND("study", "study STUDY.yaml [-o OUTDIR] [-j N] [--set key.path=value ...] [-v|-q]",
                "run every case of a trade study: study.csv, search.csv, sensitivity.csv (docs/studies.md)",
                "  -o, --output DIR  output directory (default: output.dir of the study, else\n"
                "                    out/<name> beside the study file); finished cases there are kept\n"
                "  -j, --jobs N      cases run in parallel (0, the default: all cores)\n"
                "  --set K=V         override a key of the base scenario in every case (repeatable)\n",
                study, 15)

}  // namespace pntfuse::cli
