#include "internal.hpp"

#include <pntfuse/runtime/columns.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <chrono>
#include <cstdio>
#include <set>

namespace pntfuse::runtime {

using namespace report_detail;

PlotFormat parse_plot_format(const std::string& name) {
  if (name == "png") return PlotFormat::png;
  if (name == "svg") return PlotFormat::svg;
  throw std::invalid_argument("expected png or svg, found '" + name + "'");
}

const char* extension(PlotFormat format) { return format == PlotFormat::png ? "png" : "svg"; }

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Figures drawn at once: options.jobs, or one per hardware thread.
std::size_t drawing_jobs(const PlotOptions& options) {
  if (options.jobs > 0) return options.jobs;
  return std::max(1u, std::thread::hardware_concurrency());
}

// A rough relative cost of drawing a figure: its canvas (encoding), its panels, each line, and
// each filled area (band), which costs about ten lines.
double drawing_cost(const Figure& figure) {
  double cost = 20.0;
  for (const auto& panel : figure.panels) {
    cost += 2.0;
    for (const auto& line : panel.lines) cost += line.y_low.empty() ? 1.0 : 10.0;
  }
  return cost;
}

// Every figure is attempted; the first failure (in figure order) is thrown, naming the figures
// that failed after it. Errors other than PlotError propagate as they are.
void throw_failures(const std::vector<Figure>& figures,
                    const std::vector<std::exception_ptr>& errors) {
  std::exception_ptr first;
  std::string others;
  std::size_t n_others = 0;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    if (!errors[i]) continue;
    if (!first) {
      first = errors[i];
      continue;
    }
    others += (n_others++ ? ", '" : "'") + figures[i].name + "'";
  }
  if (!first) return;
  try {
    std::rethrow_exception(first);
  } catch (const PlotError& e) {
    if (n_others == 0) throw;
    throw PlotError(std::string(e.what()) + " (also failed: " + std::to_string(n_others) +
                    (n_others == 1 ? " more figure, " : " more figures, ") + others + ")");
  }
}

// Draws up to drawing_jobs() figures at once, each into plots_dir/<name>.<ext> (atomically).
std::vector<HtmlFigure> render_all(const std::vector<Figure>& figures, const fs::path& plots_dir,
                                   const PlotOptions& options, const Logger& logger,
                                   PlotResult& result) {
  std::error_code ec;
  fs::create_directories(plots_dir, ec);
  if (ec) throw PlotError("cannot create " + plots_dir.string() + ": " + ec.message());
  std::vector<fs::path> rendered(figures.size());
  std::vector<double> seconds(figures.size(), 0.0);
  std::vector<std::exception_ptr> errors(figures.size());
  // The dearest figures first, so that the last one to finish is a cheap one.
  std::vector<std::size_t> order(figures.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return drawing_cost(figures[a]) > drawing_cost(figures[b]);
  });
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k; (k = next++) < figures.size();) {
      const std::size_t i = order[k];
      const auto start = std::chrono::steady_clock::now();
      try {
        const fs::path file = plots_dir / (figures[i].name + "." + extension(options.format));
        write_file_atomic(file, draw_figure(figures[i], options));
        rendered[i] = file;
      } catch (const PlotError& e) {  // every failure names its figure
        const std::string what = e.what();
        const std::string name = "'" + figures[i].name + "'";
        errors[i] = what.find(name) != std::string::npos
                        ? std::current_exception()
                        : std::make_exception_ptr(PlotError("figure " + name + ": " + what));
      } catch (...) {
        errors[i] = std::current_exception();
      }
      seconds[i] = seconds_since(start);
    }
  };
  const std::size_t jobs = std::clamp<std::size_t>(drawing_jobs(options), 1,
                                                    std::max<std::size_t>(figures.size(), 1));
  std::vector<std::thread> threads;
  for (std::size_t j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  throw_failures(figures, errors);
  std::vector<HtmlFigure> html;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    if (logger.enabled(LogLevel::debug)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3f", seconds[i]);
      logger.debug("plot: " + rendered[i].string() + " in " + buf + " s");
    }
    result.figures.push_back(rendered[i]);
    html.push_back({rendered[i], figures[i].caption});
  }
  return html;
}

bool glob_match(const char* pattern, const char* text) {
  if (*pattern == '\0') return *text == '\0';
  if (*pattern == '*')
    return glob_match(pattern + 1, text) || (*text != '\0' && glob_match(pattern, text + 1));
  return *text == *pattern && glob_match(pattern + 1, text + 1);
}

std::string describe(const RunData& r) { return "'" + r.name + "' (" + r.dir.string() + ")"; }

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// The states to overlay; throws ReportInputError when they are not in every run.
std::vector<std::string> common_states(const std::vector<RunData>& runs,
                                       const std::vector<std::string>& patterns) {
  std::vector<std::string> wanted;  // union of the selected states, first-seen order
  for (const auto& r : runs)
    for (const auto& s : r.states) {
      const bool selected =
          patterns.empty() || std::any_of(patterns.begin(), patterns.end(), [&](const auto& p) {
            return glob_match(p.c_str(), s.c_str());
          });
      if (selected && std::find(wanted.begin(), wanted.end(), s) == wanted.end())
        wanted.push_back(s);
    }
  if (wanted.empty())
    throw ReportInputError("cannot compare: no state matches --states " + join(patterns));
  std::vector<std::string> problems;
  for (const auto& r : runs) {
    std::vector<std::string> missing;
    for (const auto& s : wanted)
      if (std::find(r.states.begin(), r.states.end(), s) == r.states.end()) missing.push_back(s);
    if (!missing.empty()) problems.push_back("run " + describe(r) + " lacks " + join(missing));
  }
  if (!problems.empty()) {
    std::string msg = "cannot compare: the runs have different state sets: ";
    for (std::size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
    throw ReportInputError(msg + " (select states present in every run with --states)");
  }
  return wanted;
}

}  // namespace

PlotResult plot_run(const std::filesystem::path& out_dir, const PlotOptions& options,
                    const Logger& logger) {
  const auto start = std::chrono::steady_clock::now();
  const RunData run = load_run(out_dir, options.max_runs_drawn);
  if (logger.enabled(LogLevel::debug)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", seconds_since(start));
    logger.debug(std::string("plot: output files read in ") + buf + " s");
  }
  const auto figures = run_figures(run, options);
  PlotResult result;
  const auto html = render_all(figures, out_dir / kPlotsDir, options, logger, result);
  if (options.write_html) {
    result.html = out_dir / kReportHtml;
    write_file_atomic(result.html, run_report_html(run, html, options.format));
  }
  result.wall_time_s = seconds_since(start);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", result.wall_time_s);
  // No directory named: `run` draws into its staging directory (OutputTransaction).
  logger.info("plots: " + std::to_string(result.figures.size()) + " figures" +
              (options.write_html ? " and report.html" : "") + " (" + buf + " s)");
  return result;
}

std::optional<PlotResult> plot_run_if_enabled(const std::filesystem::path& out_dir,
                                              const PlotOptions& options, const Logger& logger) {
  if (!options.enabled) return std::nullopt;
  return plot_run(out_dir, options, logger);
}

PlotResult plot_study(const std::filesystem::path& study_dir, const PlotOptions& options, const Logger& logger) {
  const auto start = std::chrono::steady_clock::now();
  const YAML::Node study = parse_json_file(study_dir / "study.json");
  const auto figures = study_figures(study_dir, study);
  PlotResult result;
  const auto html = render_all(figures, study_dir / "plots", options, logger, result);
  if (options.write_html) {
    result.html = study_dir / "study.html";
    write_file_atomic(result.html, study_report_html(study_dir, study, html, options.format));
  }
  result.wall_time_s = seconds_since(start);
  logger.info("study plots: " + std::to_string(result.figures.size()) + " figures in " +
              (study_dir / "plots").string() + (options.write_html ? " and study.html" : ""));
  return result;
}

PlotResult compare_runs(const std::vector<std::filesystem::path>& run_dirs,
                        const std::filesystem::path& out_dir, const CompareOptions& options,
                        const Logger& logger) {
  const auto start = std::chrono::steady_clock::now();
  if (run_dirs.size() < 2)
    throw ReportInputError("compare needs at least two output directories, got " +
                           std::to_string(run_dirs.size()));
  std::vector<RunData> runs;
  for (const auto& d : run_dirs) runs.push_back(load_run(d, 0));
  // Legend entries must tell the runs apart.
  for (std::size_t i = 0; i < runs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (runs[i].name == runs[j].name) runs[i].name += " [" + runs[i].dir.string() + "]";
  const auto states = common_states(runs, options.states);
  const auto figures = compare_figures(runs, states, options.plot);
  PlotResult result;
  const auto html = render_all(figures, out_dir / kPlotsDir, options.plot, logger, result);
  if (options.plot.write_html) {
    result.html = out_dir / kReportHtml;
    write_file_atomic(result.html, compare_report_html(runs, states, html, options.plot.format));
  }
  result.wall_time_s = seconds_since(start);
  logger.info("compare: " + std::to_string(result.figures.size()) + " figures in " +
              (out_dir / kPlotsDir).string());
  return result;
}

}  // namespace pntfuse::runtime
