#pragma once
// Figures and the HTML report of a run, drawn from the output files of its output directory
// (docs/cli.md "Outputs": covariance.csv, derived.csv, monte_carlo.csv, runs/run_XXXX.csv, error_budget*,
// summary.json), and overlays of several runs. Figures are drawn in-process (PNG or SVG, text in
// the embedded DejaVu Sans font): nothing beyond the library is needed at run time.
#include <pntfuse/logging.hpp>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pntfuse::runtime {

enum class PlotFormat { png, svg };

// "png" | "svg"; anything else throws std::invalid_argument naming the accepted values.
PlotFormat parse_plot_format(const std::string& name);
const char* extension(PlotFormat format);

struct PlotOptions {
  bool enabled = true;                  // scenario `output.plots`
  PlotFormat format = PlotFormat::png;  // scenario `output.plot_format`
  int width_px = 1200;                  // size of one figure; series are drawn as their
  int height_px = 900;                  // min/max envelope per pixel column of a panel
  std::size_t max_runs_drawn = 50;      // Monte Carlo runs drawn in grey
  unsigned jobs = 0;  // figures drawn at once (threads); 0: std::thread::hardware_concurrency()
  bool write_html = true;                  // OUTDIR/report.html (compare: DIR/report.html)
};

// Input files missing, malformed or inconsistent (e.g. compare of runs with different states);
// what() is one line naming the file (and line) or the runs and states. CLI exit code 2.
class ReportInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A figure could not be drawn or an output file could not be written; what() names the figure
// or the file.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PlotResult {
  std::vector<std::filesystem::path> figures;  // in the order shown in the report
  std::filesystem::path html;                  // empty when write_html is false
  double wall_time_s = 0.0;
};

// Draws every figure of one run into OUT_DIR/plots/ and writes OUT_DIR/report.html.
// Throws ReportInputError or PlotError. Ignores options.enabled.
PlotResult plot_run(const std::filesystem::path& out_dir, const PlotOptions& options,
                    const Logger& logger = null_logger());

// What `pntfuse run` calls after writing its outputs: nothing (nullopt) when options.enabled
// is false, else plot_run.
std::optional<PlotResult> plot_run_if_enabled(const std::filesystem::path& out_dir,
                                              const PlotOptions& options,
                                              const Logger& logger = null_logger());

// Draws the figures of a study directory (pntfuse study) into STUDY_DIR/plots/ and writes
// STUDY_DIR/study.html (the table of study.csv, search.csv and sensitivity.csv, the figures):
// each metric against each numeric varied key (one line per combination of the other varied
// keys, requirements as dashed lines, a log axis for log ranges), a heatmap over each pair of
// numeric keys of a grid, grouped bars over the sensor pairings when no numeric key varies, and
// a tornado chart of the sensitivities. Throws like plot_run.
PlotResult plot_study(const std::filesystem::path& study_dir, const PlotOptions& options,
                      const Logger& logger = null_logger());

struct CompareOptions {
  PlotOptions plot;
  // States to overlay, as `<label>.<state>` names or globs with `*` (e.g. "ins.pos_*");
  // empty = all states, which must then be the same in every run.
  std::vector<std::string> states;
};

// Overlays the 3-sigma of the same states from several runs (legend: scenario names) into
// OUT_DIR (figures + report.html). Runs whose state sets differ throw ReportInputError naming
// the runs and the missing states.
PlotResult compare_runs(const std::vector<std::filesystem::path>& run_dirs,
                        const std::filesystem::path& out_dir, const CompareOptions& options,
                        const Logger& logger = null_logger());

}  // namespace pntfuse::runtime
