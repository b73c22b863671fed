#include "internal.hpp"

#include <pntfuse/runtime/columns.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace pntfuse::runtime::report_detail {

namespace {

constexpr Rgb kSigmaBlue = 0x1f4e9e;  // filter ±3σ in every run figure
constexpr Rgb kSmoothedOrange = 0xd95f02;  // RTS-smoothed ±3σ (covariance_smoothed.csv)

Rgb palette(std::size_t i) {
  static const Rgb colours[] = {0x1f77b4, 0xd62728, 0x2ca02c, 0xff7f0e, 0x9467bd,
                                0x8c564b, 0xe377c2, 0x17becf, 0xbcbd22, 0x7f7f7f};
  return colours[i % 10];
}

Style style(Rgb colour, double width_px, int dash = 1) {
  return {Style::Kind::lines, colour, width_px, dash};
}

Style filled(Style::Kind kind, Rgb colour) { return {kind, colour, 1.0, 1}; }

std::string file_stem(const std::string& text) {
  std::string out;
  for (char c : text) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

// Up to 3 panels stacked; 4..6 in 2 columns.
void set_layout(Figure& fig, std::size_t panels) {
  fig.cols = panels > 3 ? 2 : 1;
  fig.rows = static_cast<int>(panels > 3 ? (panels + 1) / 2 : std::max<std::size_t>(panels, 1));
}

// States of a run grouped per block and quantity, in file order.
struct Group {
  std::string label, group;
  std::vector<std::string> states;  // "<label>.<state>"
};

std::vector<Group> group_states(const std::vector<std::string>& states) {
  std::vector<Group> groups;
  for (const auto& s : states) {
    const auto [label, state] = split_state(s);
    const std::string g = state_group(state);
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const Group& x) { return x.label == label && x.group == g; });
    if (it == groups.end()) groups.push_back({label, g, {s}});
    else it->states.push_back(s);
  }
  return groups;
}

// Pixel columns of a figure's time axis: series are reduced to their min/max envelope per column.
struct Envelope {
  double t_from_s, t_to_s;
  std::size_t columns;
};

// y * y_scale against t / x_divisor, reduced to its envelope (scaling keeps the extremes' samples).
Line make_line(const std::vector<double>& t_s, const std::vector<double>& y, double x_divisor,
               double y_scale, const Envelope& env, std::string title, Style with) {
  Line line;
  const auto kept = envelope_indices(t_s, {&y}, env.t_from_s, env.t_to_s, env.columns);
  line.x.resize(kept.size());
  line.y.resize(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    line.x[k] = t_s[kept[k]] / x_divisor;
    line.y[k] = y[kept[k]] * y_scale;
  }
  line.title = std::move(title);
  line.style = with;
  return line;
}

// Figures of one group, at most 6 panels each (3 rows, 2 columns beyond 3 panels).
template <class PanelFor>
void add_group_figures(const Group& g, const std::string& stem_prefix,
                       const std::string& title_suffix, const TimeAxis& axis,
                       std::pair<double, double> t_range_s, const std::vector<Shade>& shades,
                       const PlotOptions& options, PanelFor&& panel_for,
                       std::vector<Figure>& figures) {
  const Unit unit = unit_for_state(split_state(g.states.front()).second);
  for (std::size_t first = 0; first < g.states.size(); first += 6) {
    const std::size_t n = std::min<std::size_t>(6, g.states.size() - first);
    Figure fig;
    fig.name = file_stem(stem_prefix + g.label + "_" + g.group);
    if (g.states.size() > 6) fig.name += "_" + std::to_string(first / 6 + 1);
    fig.title = g.label + ": " + unit.quantity + " " + title_suffix;
    fig.caption = fig.title + " [" + unit.symbol + "]";
    fig.xlabel = axis.label;
    fig.xrange =
        std::make_pair(t_range_s.first / axis.divisor_s, t_range_s.second / axis.divisor_s);
    set_layout(fig, n);
    const Envelope env{t_range_s.first, t_range_s.second, envelope_columns(options, fig.cols)};
    for (const auto& sh : shades) fig.shades.push_back({sh.label, sh.from_s / axis.divisor_s,
                                                        sh.to_s / axis.divisor_s});
    for (std::size_t i = first; i < first + n; ++i) {
      Panel p = panel_for(g.states[i], unit, env);
      p.title = g.states[i];
      p.ylabel = split_state(g.states[i]).second + " [" + unit.symbol + "]";
      fig.panels.push_back(std::move(p));
    }
    figures.push_back(std::move(fig));
  }
}

// ±3σ of a column of `table` (its name: the state without `prefix`), as in covariance figures;
// with `smoothed` (covariance_smoothed.csv, same layout) its ±3σ dashed beside the filtered one.
auto sigma_panel(const Table& table, const TimeAxis& axis, const std::string& prefix,
                 const Table* smoothed = nullptr) {
  return [&table, &axis, prefix, smoothed](const std::string& state, const Unit& unit, const Envelope& env) {
    const auto& t = table.at(kTimeColumn);
    const auto& sigma = table.at(state.substr(prefix.size()));
    Panel p;
    const char* filtered_label = smoothed ? "filtered ±3σ" : "±3σ";
    p.lines.push_back(make_line(t, sigma, axis.divisor_s, 3.0 * unit.per_si, env, filtered_label, style(kSigmaBlue, 1.6)));
    p.lines.push_back(make_line(t, sigma, axis.divisor_s, -3.0 * unit.per_si, env, "", style(kSigmaBlue, 1.6)));
    if (smoothed) {
      const auto& ts = smoothed->at(kTimeColumn);
      const auto& sigma_s = smoothed->at(state.substr(prefix.size()));
      p.lines.push_back(make_line(ts, sigma_s, axis.divisor_s, 3.0 * unit.per_si, env, "smoothed ±3σ",
                                  style(kSmoothedOrange, 1.6, 2)));
      p.lines.push_back(make_line(ts, sigma_s, axis.divisor_s, -3.0 * unit.per_si, env, "",
                                  style(kSmoothedOrange, 1.6, 2)));
    }
    return p;
  };
}

void error_budget_figures(const RunData& run, const PlotOptions& options, const TimeAxis& axis,
                          std::vector<Figure>& figures) {
  const fs::path budget_file = run.dir / kErrorBudgetCsv;
  if (!fs::exists(budget_file)) return;
  const auto rows = read_text_csv(budget_file);
  if (rows.empty()) throw ReportInputError(budget_file.string() + ": empty file");
  const auto& header = rows.front();
  auto col = [&](const std::string& name) {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw ReportInputError(budget_file.string() + ":1: missing column '" + name +
                             "' (expected source,state,final_variance,final_share,"
                             "peak_variance,peak_share)");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_source = col("source"), c_state = col("state"),
                    c_final = col("final_variance");
  std::vector<std::string> sources, states;
  std::map<std::pair<std::string, std::string>, double> final_variance;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    const std::string where = budget_file.string() + ":" + std::to_string(r + 1);
    if (row.size() != header.size())
      throw ReportInputError(where + ": expected " + std::to_string(header.size()) +
                             " columns, found " + std::to_string(row.size()));
    char* end = nullptr;
    const double v = std::strtod(row[c_final].c_str(), &end);
    if (row[c_final].empty() || *end != '\0')
      throw ReportInputError(where + ": expected a number in column 'final_variance', found '" +
                             row[c_final] + "'");
    if (std::find(sources.begin(), sources.end(), row[c_source]) == sources.end())
      sources.push_back(row[c_source]);
    if (std::find(states.begin(), states.end(), row[c_state]) == states.end())
      states.push_back(row[c_state]);
    final_variance[{row[c_source], row[c_state]}] = v;
  }
  if (sources.empty()) return;

  auto is_pos_vel = [](const std::string& s) {
    const std::string g = state_group(split_state(s).second);
    return g == "pos" || g == "vel";
  };
  std::vector<std::string> shown;
  std::copy_if(states.begin(), states.end(), std::back_inserter(shown), is_pos_vel);
  if (shown.empty()) shown = states;

  // Bar chart of final variance shares: painter's order, tallest cumulative bar first.
  {
    Figure fig;
    fig.name = "error_budget_final";
    fig.title = "Error budget: share of the final variance per source";
    fig.caption = fig.title + " [%]";
    fig.xlabel = "state";
    fig.xrange = std::make_pair(-0.6, static_cast<double>(shown.size()) - 0.4);
    Panel panel;
    panel.title = "final variance share";
    panel.ylabel = "share of variance [%]";
    panel.yrange = std::make_pair(0.0, 100.0);
    panel.shaded = false;
    for (std::size_t i = 0; i < shown.size(); ++i)
      panel.xtics.emplace_back(static_cast<double>(i), shown[i]);
    std::vector<std::vector<double>> cumulative(sources.size(),
                                                std::vector<double>(shown.size(), 0.0));
    for (std::size_t i = 0; i < shown.size(); ++i) {
      double total = 0.0;
      for (const auto& s : sources) total += final_variance[{s, shown[i]}];
      double acc = 0.0;
      for (std::size_t k = 0; k < sources.size(); ++k) {
        acc += final_variance[{sources[k], shown[i]}];
        cumulative[k][i] = total > 0.0 ? 100.0 * acc / total : NAN;
      }
    }
    for (std::size_t k = sources.size(); k-- > 0;) {
      Line line;
      for (std::size_t i = 0; i < shown.size(); ++i) line.x.push_back(static_cast<double>(i));
      line.y = cumulative[k];
      line.title = sources[k];
      line.style = filled(Style::Kind::boxes, palette(k));
      panel.lines.push_back(std::move(line));
    }
    fig.panels.push_back(std::move(panel));
    figures.push_back(std::move(fig));
  }

  // Stacked variance shares vs time, from the per-source 1-sigma series.
  std::vector<fs::path> files;
  for (const auto& s : sources) {
    files.push_back(run.dir / kErrorBudgetDir / (s + ".csv"));
    if (!fs::exists(files.back())) return;  // final shares only
  }
  std::vector<Table> series(files.size());
  parallel_for(files.size(), [&](std::size_t k) {
    series[k] = read_numeric_csv(files[k], shown);  // the states drawn, not all of them
  });
  for (const auto& tab : series)
    if (tab.rows() != series.front().rows())
      throw ReportInputError(tab.file.string() + ": " + std::to_string(tab.rows()) +
                             " rows, but " + series.front().file.string() + " has " +
                             std::to_string(series.front().rows()));
  const auto& t = series.front().at(kTimeColumn);
  const std::size_t n = t.size();
  std::vector<Group> groups = group_states(shown);
  std::map<std::string, std::vector<std::string>> per_block;  // label → states, in order
  std::vector<std::string> labels;
  for (const auto& g : groups) {
    if (!per_block.count(g.label)) labels.push_back(g.label);
    auto& v = per_block[g.label];
    v.insert(v.end(), g.states.begin(), g.states.end());
  }
  for (const auto& label : labels) {
    const auto& block_states = per_block[label];
    Figure fig;
    fig.name = file_stem("error_budget_" + label);
    fig.title = "Error budget of " + label + ": share of the variance per source";
    fig.caption = fig.title + " [%]";
    fig.xlabel = axis.label;
    fig.xrange = std::make_pair(t.front() / axis.divisor_s, t.back() / axis.divisor_s);
    const std::size_t n_panels = std::min<std::size_t>(block_states.size(), 6);
    set_layout(fig, n_panels);
    const std::size_t columns = envelope_columns(options, fig.cols);
    for (const auto& sh : run.shades)
      fig.shades.push_back({sh.label, sh.from_s / axis.divisor_s, sh.to_s / axis.divisor_s});
    for (std::size_t si = 0; si < block_states.size() && si < 6; ++si) {
      const std::string& state = block_states[si];
      std::vector<std::vector<double>> var;
      for (const auto& tab : series) {
        const auto& sigma = tab.at(state);
        std::vector<double> v(n);
        for (std::size_t i = 0; i < n; ++i) v[i] = sigma[i] * sigma[i];
        var.push_back(std::move(v));
      }
      Panel panel;
      panel.title = state;
      panel.ylabel = "share [%]";
      panel.yrange = std::make_pair(0.0, 100.0);
      panel.shades_in_front = true;
      std::vector<double> below(n, 0.0), total(n, 0.0);
      for (const auto& v : var)
        for (std::size_t i = 0; i < n; ++i) total[i] += v[i];
      std::vector<double> lo(n), hi(n);
      for (std::size_t k = 0; k < series.size(); ++k) {
        for (std::size_t i = 0; i < n; ++i) {
          lo[i] = total[i] > 0.0 ? 100.0 * below[i] / total[i] : NAN;
          hi[i] = total[i] > 0.0 ? 100.0 * (below[i] + var[k][i]) / total[i] : NAN;
          below[i] += var[k][i];
        }
        // The band's envelope: the extremes of both its edges in every pixel column.
        Line line;
        const auto kept = envelope_indices(t, {&hi, &lo}, t.front(), t.back(), columns);
        for (const std::size_t i : kept) {
          line.x.push_back(t[i] / axis.divisor_s);
          line.y.push_back(hi[i]);
          line.y_low.push_back(lo[i]);
        }
        line.title = si == static_cast<std::size_t>(fig.cols - 1) ? sources[k] : "";
        line.style = filled(Style::Kind::band, palette(k));
        panel.lines.push_back(std::move(line));
      }
      fig.panels.push_back(std::move(panel));
    }
    figures.push_back(std::move(fig));
  }
}

}  // namespace

std::vector<Figure> run_figures(const RunData& run, const PlotOptions& options) {
  std::vector<Figure> figures;
  const TimeAxis axis = time_axis_for(run.t_end_s - run.t_begin_s);
  const auto t_range_s = std::make_pair(run.t_begin_s, run.t_end_s);
  const Rgb blue = kSigmaBlue;
  const Rgb red = 0xc8102e;

  for (const auto& g : group_states(run.states)) {
    if (run.monte_carlo) {
      const Table& mc = *run.monte_carlo;
      const auto& t = mc.at(kTimeColumn);
      add_group_figures(
          g, "", "(Monte Carlo, ±3σ)", axis, t_range_s, run.shades, options,
          [&](const std::string& state, const Unit& unit, const Envelope& env) {
            Panel p;
            bool first = true;
            for (const auto& r : run.runs) {
              const int c = r.column(state);
              if (c < 0) continue;
              p.lines.push_back(make_line(
                  r.values.front(), r.values[static_cast<std::size_t>(c)], axis.divisor_s,
                  unit.per_si, env,
                  first ? "runs (" + std::to_string(run.runs.size()) + " of " +
                              std::to_string(run.runs_available) + " stored)"
                        : "",
                  style(0xa8a8a8, 0.5)));
              first = false;
            }
            const auto& mean = mc.at(state + kMeanSuffix);
            const auto& stdev = mc.at(state + kStdSuffix);
            const auto& sigma = mc.at(state + kSigmaSuffix);
            std::vector<double> up(t.size()), down(t.size()), s3(t.size()), ms3(t.size());
            for (std::size_t i = 0; i < t.size(); ++i) {
              up[i] = mean[i] + 3.0 * stdev[i];
              down[i] = mean[i] - 3.0 * stdev[i];
              s3[i] = 3.0 * sigma[i];
              ms3[i] = -3.0 * sigma[i];
            }
            p.lines.push_back(make_line(t, mean, axis.divisor_s, unit.per_si, env,
                                        "ensemble mean", style(red, 1.0, 3)));
            p.lines.push_back(make_line(t, up, axis.divisor_s, unit.per_si, env,
                                        "ensemble mean ±3σ", style(red, 1.6)));
            p.lines.push_back(
                make_line(t, down, axis.divisor_s, unit.per_si, env, "", style(red, 1.6)));
            p.lines.push_back(make_line(t, s3, axis.divisor_s, unit.per_si, env,
                                        "filter ±3σ", style(blue, 1.6, 2)));
            p.lines.push_back(
                make_line(t, ms3, axis.divisor_s, unit.per_si, env, "", style(blue, 1.6, 2)));
            return p;
          },
          figures);
    } else {
      add_group_figures(g, "", "(±3σ)", axis, t_range_s, run.shades, options,
                        sigma_panel(*run.covariance, axis, "", run.smoothed ? &*run.smoothed : nullptr), figures);
    }
  }
  if (run.derived && !run.monte_carlo) {
    // One figure per unit: "derived.<quantity>" names group the columns as states do.
    std::vector<Group> groups;
    for (std::size_t c = 1; c < run.derived->columns.size(); ++c) {
      const std::string& quantity = run.derived->columns[c];
      const std::string group = file_stem(unit_for_state(quantity).quantity);
      auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& x) { return x.group == group; });
      if (it == groups.end()) groups.push_back({"derived", group, {"derived." + quantity}});
      else it->states.push_back("derived." + quantity);
    }
    for (const Group& g : groups)
      add_group_figures(g, "", "(±3σ)", axis, t_range_s, run.shades, options,
                        sigma_panel(*run.derived, axis, "derived."), figures);
  }
  error_budget_figures(run, options, axis, figures);
  return figures;
}

std::vector<Figure> compare_figures(const std::vector<RunData>& runs,
                                    const std::vector<std::string>& states,
                                    const PlotOptions& options) {
  std::vector<Figure> figures;
  double t0 = INFINITY, t1 = -INFINITY;
  for (const auto& r : runs) t0 = std::min(t0, r.t_begin_s), t1 = std::max(t1, r.t_end_s);
  const TimeAxis axis = time_axis_for(t1 - t0);
  // Outages are shaded only when every run has the same ones.
  const bool same_shades = std::all_of(runs.begin(), runs.end(), [&](const RunData& r) {
    return r.shades.size() == runs.front().shades.size() &&
           std::equal(r.shades.begin(), r.shades.end(), runs.front().shades.begin(),
                      [](const Shade& a, const Shade& b) {
                        return a.label == b.label && a.from_s == b.from_s && a.to_s == b.to_s;
                      });
  });
  const std::vector<Shade> no_shades;
  for (const auto& g : group_states(states)) {
    add_group_figures(
        g, "compare_", "(±3σ per run)", axis, std::make_pair(t0, t1),
        same_shades ? runs.front().shades : no_shades, options,
        [&](const std::string& state, const Unit& unit, const Envelope& env) {
          Panel p;
          for (std::size_t k = 0; k < runs.size(); ++k) {
            const RunData& r = runs[k];
            const Table& tab = r.covariance ? *r.covariance : *r.monte_carlo;
            const auto& sigma = tab.at(r.covariance ? state : state + kSigmaSuffix);
            const auto& t = tab.at(kTimeColumn);
            p.lines.push_back(make_line(t, sigma, axis.divisor_s, 3.0 * unit.per_si, env,
                                        r.name + " ±3σ",
                                        style(palette(k), 1.6)));
            p.lines.push_back(make_line(t, sigma, axis.divisor_s, -3.0 * unit.per_si, env, "",
                                        style(palette(k), 1.6)));
          }
          return p;
        },
        figures);
  }
  return figures;
}

namespace {

// A CSV of the study directory: its header and rows of text cells.
struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? header.size() : static_cast<std::size_t>(it - header.begin());
  }
};

TextTable read_table(const fs::path& file) {
  TextTable t;
  auto rows = read_text_csv(file);
  if (rows.empty()) return t;
  t.header = rows.front();
  t.rows.assign(rows.begin() + 1, rows.end());
  return t;
}

bool number_cell(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(value);
}

std::string joined(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

// "k=v, ..." of the keys `keys` in a row of study.csv.
std::string combination(const TextTable& cases, const std::vector<std::string>& row,
                        const std::vector<std::string>& keys) {
  std::vector<std::string> parts;
  for (const std::string& k : keys) parts.push_back(k + "=" + row[cases.column(k)]);
  return joined(parts, ", ");
}

// A row of study.csv whose case ran and that holds every column of `columns`.
bool ok_row(const TextTable& cases, const std::vector<std::string>& row, const std::vector<std::size_t>& columns) {
  const std::size_t status = cases.column("status");
  return row.size() > std::max(status, *std::max_element(columns.begin(), columns.end())) && row[status] == "ok";
}

// The requirement's bounds as dashed horizontal lines over [x_from, x_to].
std::vector<Line> requirement_lines(const YAML::Node& requirement, double x_from, double x_to) {
  std::vector<Line> lines;
  if (!requirement || !std::isfinite(x_from)) return lines;
  for (const char* bound : {"max", "min"})
    if (requirement[bound]) {
      Line limit;
      limit.x = {x_from, x_to};
      limit.y = {requirement[bound].as<double>(), requirement[bound].as<double>()};
      limit.title = std::string("requirement ") + bound;
      limit.style = style(0x000000, 1.5, 2);
      lines.push_back(limit);
    }
  return lines;
}

// Metric against one numeric varied key: a line per combination of the other varied keys.
Figure metric_figure(const TextTable& cases, const YAML::Node& axis, const std::vector<std::string>& others,
                     const std::string& metric, const YAML::Node& requirement) {
  const std::string key = axis["key"].as<std::string>();
  Figure fig;
  fig.name = "study_" + file_stem(metric) + "_vs_" + file_stem(key);
  fig.title = metric + " vs " + key;
  fig.caption = fig.title + (others.empty() ? "" : ", one line per " + joined(others, " × "));
  fig.xlabel = key;
  fig.log_x = axis["log"] && axis["log"].as<bool>();
  Panel panel;
  panel.title = metric;
  panel.ylabel = metric;
  panel.shaded = false;
  const std::size_t x_col = cases.column(key), y_col = cases.column(metric);
  std::map<std::string, Line> lines;  // by the other keys' values
  std::vector<std::string> order;
  double x_min = INFINITY, x_max = -INFINITY;
  for (const auto& row : cases.rows) {
    double x = 0.0, y = 0.0;
    if (!ok_row(cases, row, {x_col, y_col}) || !number_cell(row[x_col], x) || !number_cell(row[y_col], y)) continue;
    const std::string title = combination(cases, row, others);
    if (!lines.count(title)) order.push_back(title);
    Line& line = lines[title];
    line.title = title;
    line.x.push_back(x);
    line.y.push_back(y);
    x_min = std::min(x_min, x);
    x_max = std::max(x_max, x);
  }
  for (std::size_t i = 0; i < order.size(); ++i) {
    Line& line = lines[order[i]];
    line.style = {Style::Kind::linespoints, palette(i), 2.0, 1};
    panel.lines.push_back(line);
  }
  for (Line& limit : requirement_lines(requirement, x_min, x_max)) panel.lines.push_back(std::move(limit));
  fig.panels.push_back(std::move(panel));
  return fig;
}

// A grid value as a tic label: a log range's values have more digits than the figure shows.
std::string tic_label(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", value);
  return buf;
}

// The distinct numbers of a column over the rows that ran, ascending.
std::set<double> distinct_numbers(const TextTable& cases, std::size_t column) {
  std::set<double> values;
  for (const auto& row : cases.rows) {
    double v = 0.0;
    if (ok_row(cases, row, {column}) && number_cell(row[column], v)) values.insert(v);
  }
  return values;
}

// Metric over two numeric varied keys of a grid: a cell per case on the grid of their values
// (evenly spaced per value, so a log range is drawn on a log scale), a panel per combination of
// the other keys (6 per figure), × on the cases that fail the metric's requirement.
void heatmap_figures(const TextTable& cases, const std::string& key_x, const std::string& key_y,
                     const std::vector<std::string>& others, const std::string& metric, std::vector<Figure>& figures) {
  const std::size_t x_col = cases.column(key_x), y_col = cases.column(key_y), z_col = cases.column(metric),
                    pass_col = cases.column("pass_" + metric);
  const auto xs = distinct_numbers(cases, x_col), ys = distinct_numbers(cases, y_col);
  if (xs.size() < 2 || ys.size() < 2) return;
  auto index_of = [](const std::set<double>& values, double v) {
    return static_cast<double>(std::distance(values.begin(), values.find(v)));
  };
  std::map<std::string, std::map<std::pair<double, double>, double>> cells;  // per combination
  std::map<std::string, Line> failing;
  std::vector<std::string> order;
  for (const auto& row : cases.rows) {
    double x = 0.0, y = 0.0, z = 0.0;
    if (!ok_row(cases, row, {x_col, y_col, z_col}) || !number_cell(row[x_col], x) || !number_cell(row[y_col], y) ||
        !number_cell(row[z_col], z))
      continue;
    const std::string title = combination(cases, row, others);
    if (!cells.count(title)) order.push_back(title);
    cells[title][{index_of(xs, x), index_of(ys, y)}] = z;
    if (pass_col < row.size() && row[pass_col] == "fail") {
      failing[title].x.push_back(index_of(xs, x));
      failing[title].y.push_back(index_of(ys, y));
    }
  }
  for (std::size_t first = 0; first < order.size(); first += 6) {
    const std::size_t n = std::min<std::size_t>(6, order.size() - first);
    Figure fig;
    fig.name = "study_" + file_stem(metric) + "_over_" + file_stem(key_x) + "_and_" + file_stem(key_y);
    if (order.size() > 6) fig.name += "_" + std::to_string(first / 6 + 1);
    fig.title = metric + " over " + key_x + " × " + key_y;
    fig.caption = fig.title + (others.empty() ? "" : ", a panel per " + joined(others, " × ")) +
                  (pass_col < cases.header.size() ? "; × marks the cases failing the requirement" : "");
    fig.xlabel = key_x;
    fig.xrange = std::make_pair(-0.5, static_cast<double>(xs.size()) - 0.5);
    set_layout(fig, n);
    for (std::size_t c = first; c < first + n; ++c) {
      Panel panel;
      panel.title = order[c].empty() ? metric : metric + ": " + order[c];
      panel.ylabel = key_y;
      panel.shaded = false;
      panel.yrange = std::make_pair(-0.5, static_cast<double>(ys.size()) - 0.5);
      for (const double v : xs) panel.xtics.emplace_back(index_of(xs, v), tic_label(v));
      for (const double v : ys) panel.ytics.emplace_back(index_of(ys, v), tic_label(v));
      Line image;  // every cell of the grid, in scan order; a case without a value is a hole
      for (std::size_t j = 0; j < ys.size(); ++j)
        for (std::size_t i = 0; i < xs.size(); ++i) {
          const auto& by_cell = cells[order[c]];
          const auto it = by_cell.find({static_cast<double>(i), static_cast<double>(j)});
          image.x.push_back(static_cast<double>(i));
          image.y.push_back(static_cast<double>(j));
          image.y_low.push_back(it == by_cell.end() ? NAN : it->second);
        }
      image.style = filled(Style::Kind::image, 0x000000);
      panel.lines.push_back(std::move(image));
      if (failing.count(order[c])) {
        Line fails = failing[order[c]];
        fails.style = filled(Style::Kind::crosses, 0xffffff);
        panel.lines.push_back(std::move(fails));
      }
      fig.panels.push_back(std::move(panel));
    }
    figures.push_back(std::move(fig));
  }
}

// Metric per sensor pairing: a group of bars per pairing, a bar per combination of the other
// (categorical) varied keys, the requirement as a dashed line.
Figure pairing_bars_figure(const TextTable& cases, const std::vector<std::string>& pairings,
                           const std::vector<std::string>& others, const std::string& metric,
                           const YAML::Node& requirement) {
  Figure fig;
  fig.name = "study_" + file_stem(metric) + "_by_sensors";
  fig.title = metric + " per sensor pairing";
  fig.caption = fig.title + (others.empty() ? "" : ", a bar per " + joined(others, " × "));
  fig.xlabel = "sensors";
  fig.xrange = std::make_pair(-0.6, static_cast<double>(pairings.size()) - 0.4);
  Panel panel;
  panel.title = metric;
  panel.ylabel = metric;
  panel.shaded = false;
  for (std::size_t g = 0; g < pairings.size(); ++g) panel.xtics.emplace_back(static_cast<double>(g), pairings[g]);
  const std::size_t s_col = cases.column("sensors"), y_col = cases.column(metric);
  std::map<std::string, std::vector<std::pair<std::size_t, double>>> bars;  // combination → (pairing, value)
  std::vector<std::string> order;
  for (const auto& row : cases.rows) {
    double y = 0.0;
    const auto g = std::find(pairings.begin(), pairings.end(), row.size() > s_col ? row[s_col] : "");
    if (!ok_row(cases, row, {s_col, y_col}) || g == pairings.end() || !number_cell(row[y_col], y)) continue;
    const std::string title = combination(cases, row, others);
    if (!bars.count(title)) order.push_back(title);
    bars[title].emplace_back(static_cast<std::size_t>(g - pairings.begin()), y);
  }
  const double width = 0.8 / static_cast<double>(std::max<std::size_t>(order.size(), 1));
  double lo = 0.0, hi = 0.0, smallest = INFINITY;
  for (std::size_t k = 0; k < order.size(); ++k) {
    Line line;
    for (const auto& [g, y] : bars[order[k]]) {
      line.x.push_back(static_cast<double>(g) - 0.4 + width * (static_cast<double>(k) + 0.5));
      line.y.push_back(y);
      line.y_low.push_back(width);
      lo = std::min(lo, y), hi = std::max(hi, y), smallest = std::min(smallest, y);
    }
    line.title = order[k].empty() ? metric : order[k];
    line.style = filled(Style::Kind::boxes, palette(k));
    panel.lines.push_back(std::move(line));
  }
  for (Line& limit : requirement_lines(order.empty() ? YAML::Node() : requirement, -0.6,
                                       static_cast<double>(pairings.size()) - 0.4)) {
    lo = std::min(lo, limit.y.front()), hi = std::max(hi, limit.y.front());
    smallest = std::min(smallest, limit.y.front());
    panel.lines.push_back(std::move(limit));
  }
  // Pairings apart by orders of magnitude (an unaided IMU against an aided one) on a log axis;
  // else from zero, where the bars stand (the widths in y_low are no values).
  fig.log_y = smallest > 0.0 && hi > 100.0 * smallest;
  panel.yrange = fig.log_y ? std::make_pair(smallest / 2.0, hi * 2.0)
                           : std::make_pair(lo < 0.0 ? lo - 0.05 * (hi - lo) : 0.0,
                                            hi + 0.08 * (hi - lo) + (hi == lo ? 1.0 : 0.0));
  fig.panels.push_back(std::move(panel));
  return fig;
}

// Tornado chart: d metric / d ln p per key, largest magnitude on top (as horizontal-ish bars
// drawn as boxes over the ranked keys).
Figure tornado_figure(const TextTable& sens, const std::string& metric) {
  Figure fig;
  fig.name = "study_sensitivity_" + file_stem(metric);
  fig.title = "Sensitivity of " + metric;
  fig.caption = fig.title + ": d " + metric + " / d ln p per key, ranked (central differences)";
  fig.xlabel = "key (rank)";
  Panel panel;
  panel.title = "d " + metric + " / d ln p";
  panel.ylabel = "d " + metric + " / d ln p";
  panel.shaded = false;
  Line bars;
  bars.style = filled(Style::Kind::boxes, palette(0));
  const std::size_t m = sens.column("metric"), key = sens.column("key"), d = sens.column("d_metric_d_ln_p");
  for (const auto& row : sens.rows) {
    double v = 0.0;
    if (row.size() <= std::max({m, key, d}) || row[m] != metric || !number_cell(row[d], v)) continue;
    panel.xtics.emplace_back(static_cast<double>(bars.x.size()), row[key]);
    bars.x.push_back(static_cast<double>(bars.x.size()));
    bars.y.push_back(v);
  }
  fig.xrange = std::make_pair(-0.6, static_cast<double>(bars.x.size()) - 0.4);
  panel.lines.push_back(std::move(bars));
  fig.panels.push_back(std::move(panel));
  return fig;
}

}  // namespace

std::vector<Figure> study_figures(const fs::path& dir, const YAML::Node& study) {
  std::vector<Figure> figures;
  const TextTable cases = read_table(dir / "study.csv");
  std::vector<std::string> metrics;
  for (const YAML::Node& m : study["metrics"]) metrics.push_back(m["name"].as<std::string>());
  std::map<std::string, YAML::Node> requirements;
  for (const YAML::Node& r : study["requirements"]) requirements[r["metric"].as<std::string>()] = r;
  auto requirement = [&](const std::string& metric) {
    return requirements.count(metric) ? requirements[metric] : YAML::Node();
  };
  std::vector<std::string> columns;  // of the varied keys
  for (const YAML::Node& a : study["vary"]) columns.push_back(a["key"] ? a["key"].as<std::string>() : "sensors");
  auto others_than = [&](const std::vector<std::string>& keys) {
    std::vector<std::string> others;
    for (const std::string& c : columns)
      if (std::find(keys.begin(), keys.end(), c) == keys.end()) others.push_back(c);
    return others;
  };
  auto varies = [](const YAML::Node& axis) {  // zipped lists may repeat one value
    const auto values = axis["values"].as<std::vector<std::string>>();
    return std::set<std::string>(values.begin(), values.end()).size() >= 2;
  };
  std::vector<std::string> numeric;  // varied keys with a line to draw
  for (const YAML::Node& a : study["vary"])
    if (a["key"] && a["numeric"] && a["numeric"].as<bool>() && varies(a)) {
      numeric.push_back(a["key"].as<std::string>());
      for (const std::string& metric : metrics)
        figures.push_back(metric_figure(cases, a, others_than({numeric.back()}), metric, requirement(metric)));
    }
  if (study["combine"] && study["combine"].as<std::string>() == "grid")
    for (std::size_t i = 0; i < numeric.size(); ++i)
      for (std::size_t j = i + 1; j < numeric.size(); ++j)
        for (const std::string& metric : metrics)
          heatmap_figures(cases, numeric[i], numeric[j], others_than({numeric[i], numeric[j]}), metric, figures);
  // With a numeric key, the pairings are lines of its figures already.
  for (const YAML::Node& a : study["vary"])
    if (a["sensors"] && varies(a) && numeric.empty())
      for (const std::string& metric : metrics)
        figures.push_back(pairing_bars_figure(cases, a["values"].as<std::vector<std::string>>(),
                                              others_than({"sensors"}), metric, requirement(metric)));
  if (fs::exists(dir / "sensitivity.csv")) {
    const TextTable sens = read_table(dir / "sensitivity.csv");
    for (const std::string& metric : metrics) figures.push_back(tornado_figure(sens, metric));
  }
  // A metric that is `never` or failed everywhere has nothing to draw.
  figures.erase(std::remove_if(figures.begin(), figures.end(),
                               [](const Figure& f) { return f.panels.front().lines.empty() || f.panels.front().lines.front().x.empty(); }),
                figures.end());
  return figures;
}

}  // namespace pntfuse::runtime::report_detail
