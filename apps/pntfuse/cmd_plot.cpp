// pntfuse plot: re-draw the figures and report.html of an earlier run from its output files.
#include "plot_args.hpp"

namespace pntfuse::cli {

// Figure size limits: below them the panels do not fit; above, a figure is no longer a figure.
constexpr int kMinWidthPx = 200;
constexpr int kMinHeightPx = 150;
constexpr int kMaxSidePx = 10000;

const char* const kPlotOptionHelp =
    "  --format F        png (default) or svg\n"
    "  --width PX        figure width in pixels, 200 to 10000 (default 1200)\n"
    "  --height PX       figure height in pixels, 150 to 10000 (default 900)\n"
    "  --no-html         figures only, no report.html\n";

std::vector<OptionSpec> plot_option_specs() {
  return {{"--format", "", true}, {"--width", "", true}, {"--height", "", true},
          {"--no-html", "", false}};
}

runtime::PlotOptions plot_options(const ParsedArgs& args) {
  runtime::PlotOptions options;
  if (const auto format = args.last("--format")) {
    try {
      options.format = runtime::parse_plot_format(*format);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("option --format: ") + e.what());
    }
  }
  if (const auto w = args.last("--width")) options.width_px = int_in_range("--width", *w, kMinWidthPx, kMaxSidePx);
  if (const auto h = args.last("--height")) options.height_px = int_in_range("--height", *h, kMinHeightPx, kMaxSidePx);
  options.write_html = !args.has("--no-html");
  return options;
}

namespace {

int plot(const std::vector<std::string>& argv) {
  const ParsedArgs args = parse_args(argv, plot_option_specs());
  const std::string out_dir = one_positional(args, "output directory");
  const runtime::PlotOptions options = plot_options(args);
  Host host(args);
  return report_exit_code([&] {
    if (std::filesystem::exists(std::filesystem::path(out_dir) / "study.json"))
      runtime::plot_study(out_dir, options, host.logger);  // a `pntfuse study` directory
    else
      runtime::plot_run(out_dir, options, host.logger);
  });
}

}  // namespace

PNTFUSE_COMMAND("plot", "plot OUTDIR [--format png|svg] [--width PX] [--height PX] [--no-html]",
                "re-draw the figures (OUTDIR/plots/) and OUTDIR/report.html of an earlier run (study.html of a study)",
                kPlotOptionHelp, plot, 40)

}  // namespace pntfuse::cli
