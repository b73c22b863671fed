#pragma once
// Internals of the report library: CSV tables, run data, figure model, renderer, HTML.
#include <pntfuse/runtime/report.hpp>

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pntfuse::runtime::report_detail {

namespace fs = std::filesystem;

// A numeric CSV: header row, then rows of numbers (column-major storage).
struct Table {
  fs::path file;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // values[column][row]
  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
  int column(const std::string& name) const;  // -1 when absent
  const std::vector<double>& at(const std::string& name) const;  // throws ReportInputError
};

// keep non-empty: only the first column and the named ones are parsed and stored (the others
// are counted, not read).
Table read_numeric_csv(const fs::path& file, const std::vector<std::string>& keep = {});
// Any CSV as strings (error_budget.csv has text columns).
std::vector<std::vector<std::string>> read_text_csv(const fs::path& file);

// Page layout shared by the figure model and the renderer: the size of the figures' text
// (px; 9 pt at 96 dpi), the width of a character of it used for margins, and the panels' left
// and (smallest) right margins in those characters.
constexpr double kFontPx = 12.0;
constexpr double kCharPx = 8.0;
constexpr int kLeftMarginChars = 11;
constexpr int kRightMarginMinChars = 3;

// Pixel columns of the plot area of one panel of a figure `cols` panels wide with the smallest
// right margin (an upper bound: a key or a colour box only narrows it), so that an envelope
// column is never wider than a pixel.
std::size_t envelope_columns(const PlotOptions& options, int cols);

// Min/max envelope at pixel resolution: [x_from, x_to] is cut into `columns` equal columns, and
// in each column (a run of consecutive samples whose x falls in it) every series of `ys` keeps
// the sample where it is smallest and the one where it is largest; the indices of the kept
// samples are returned in time (index) order. NaN and infinite values are ignored (draw_figure
// skips such points and joins their neighbours), x outside the range counts in the first or last
// column. Series of at most `columns` samples are kept whole (all indices, NaN included).
std::vector<std::size_t> envelope_indices(const std::vector<double>& x,
                                          const std::vector<const std::vector<double>*>& ys,
                                          double x_from, double x_to, std::size_t columns);
// The same for one series, as copies of the kept samples.
void envelope_min_max(const std::vector<double>& x, const std::vector<double>& y, double x_from,
                      double x_to, std::size_t columns, std::vector<double>& x_out,
                      std::vector<double>& y_out);

// Calls f(i) for every i in [0, n) on up to std::thread::hardware_concurrency() threads (the
// calling one included); the exception of the lowest failing i is rethrown after all finished.
void parallel_for(std::size_t n, const std::function<void(std::size_t)>& f);

// Writes via a temporary file in the same directory and rename(2) (AtomicFile).
void write_file_atomic(const fs::path& file, const std::string& content);
std::string read_file(const fs::path& file);
std::string base64(const std::string& bytes);
std::string html_escape(const std::string& text);

// Splits "<label>.<state>" at the last dot.
std::pair<std::string, std::string> split_state(const std::string& column);

// A shaded time window (a sensor outage).
struct Shade {
  std::string label;
  double from_s, to_s;
};

struct RunData {
  fs::path dir;
  std::string name;  // scenario name (summary.json), else the directory name
  std::string mode;  // "covariance" | "monte_carlo" | "" when unknown
  YAML::Node summary;  // parsed summary.json (null when absent)
  std::optional<Table> covariance;
  std::optional<Table> smoothed;           // covariance_smoothed.csv (fusion.smoother: rts)
  std::optional<Table> monte_carlo;
  std::optional<Table> derived;            // derived.csv (output.derived of a covariance run)
  std::vector<Table> runs;                 // runs/run_XXXX.csv, at most max_runs
  std::size_t runs_available = 0;
  std::vector<std::string> states;         // "<label>.<state>", file order
  std::vector<Shade> shades;
  double t_begin_s = 0.0, t_end_s = 0.0;
};

RunData load_run(const fs::path& dir, std::size_t max_runs);
YAML::Node parse_json_file(const fs::path& file);  // throws ReportInputError with the line

// --- figure model, drawn by draw_figure ---
using Rgb = std::uint32_t;  // 0xRRGGBB

struct Style {
  // lines: a polyline; linespoints: with a disc at each point; crosses: an × at each point;
  // band: the area between y and y_low; boxes: a bar from zero (log axis: the bottom) to y;
  // image: a cell of unit size at each (x, y), coloured by y_low.
  enum class Kind { lines, linespoints, crosses, band, boxes, image };
  Kind kind = Kind::lines;
  Rgb colour = 0x000000;
  double width_px = 1.0;  // lines
  int dash = 1;           // 1 solid, 2 dashed, 3 short dashes
};

struct Line {
  // y_low non-empty: a third column, the lower edge of a band, the width of each box (grouped
  // bars; else 0.7) or the value of each cell (image).
  std::vector<double> x, y, y_low;
  std::string title;  // empty: no key entry
  Style style;
};

struct Panel {
  std::string title;
  std::string ylabel;
  std::vector<Line> lines;
  std::vector<std::pair<double, std::string>> xtics;  // custom tic labels (bar charts)
  std::vector<std::pair<double, std::string>> ytics;  // custom tic labels (heatmaps)
  std::optional<std::pair<double, double>> yrange;
  bool shaded = true;         // draw the figure's shades
  bool shades_in_front = false;  // over opaque content (stacked areas), translucent
};

struct Figure {
  std::string name;  // file stem
  std::string title;
  std::string caption;
  std::string xlabel;
  std::optional<std::pair<double, double>> xrange;
  bool log_x = false, log_y = false;
  int rows = 1, cols = 1;
  std::vector<Panel> panels;
  std::vector<Shade> shades;  // in x units
};

// Time axis unit for a span: s up to 20 min, min up to 10 h, h beyond.
struct TimeAxis {
  double divisor_s;
  std::string label;
};
TimeAxis time_axis_for(double span_s);

// The figure as the bytes of a PNG or SVG file of options.width_px × options.height_px.
// NaN and infinite values are skipped (a line joins its neighbours); a NaN cell of an image is
// left blank.
std::string draw_figure(const Figure& figure, const PlotOptions& options);

// Figures of one run (time series of ±3σ, Monte Carlo overlays, error budget).
std::vector<Figure> run_figures(const RunData& run, const PlotOptions& options);
std::vector<Figure> compare_figures(const std::vector<RunData>& runs,
                                    const std::vector<std::string>& states,
                                    const PlotOptions& options);

// Figures of a study directory (study.json, study.csv, sensitivity.csv): each metric against
// each numeric varied key, one line per combination of the other keys, the requirement as a
// dashed line; a heatmap per metric and pair of numeric keys of a grid, a panel per combination
// of the other keys; grouped bars per metric over the sensor pairings when no numeric key
// varies; a tornado chart per metric of sensitivity.csv.
std::vector<Figure> study_figures(const fs::path& dir, const YAML::Node& study);

// Quantity and display unit of a state ("pos_n" → position, m, scale 1) or of a derived quantity
// ("along_track_position" → position, m).
struct Unit {
  std::string quantity;  // "position", "velocity", "tilt", "accel bias", "gyro bias", ...
  std::string symbol;    // "m", "m/s", "mrad", "µg", "°/h", "SI"
  double per_si;         // display value = SI value * per_si
};
Unit unit_for_state(const std::string& state);
// Group key of a state: "pos_n" → "pos", "value_3" → "value", "gyro_bias_z" → "gyro_bias".
std::string state_group(const std::string& state);

struct HtmlFigure {
  fs::path file;
  std::string caption;
};
std::string run_report_html(const RunData& run, const std::vector<HtmlFigure>& figures,
                            PlotFormat format);
std::string study_report_html(const fs::path& dir, const YAML::Node& study, const std::vector<HtmlFigure>& figures,
                              PlotFormat format);
std::string compare_report_html(const std::vector<RunData>& runs,
                                const std::vector<std::string>& states,
                                const std::vector<HtmlFigure>& figures, PlotFormat format);

}  // namespace pntfuse::runtime::report_detail
