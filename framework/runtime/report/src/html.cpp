#include "internal.hpp"

#include <pntfuse/runtime/columns.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace pntfuse::runtime::report_detail {

namespace {

const char* kStyle =
    "body{font-family:'DejaVu Sans',Arial,sans-serif;margin:1.5em auto;max-width:1250px;"
    "color:#222}h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;"
    "margin-top:1.6em}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid "
    "#ccc;padding:.25em .6em;text-align:left;vertical-align:top}th{background:#f0f0f0}"
    "td.num{text-align:right;font-family:'DejaVu Sans Mono',monospace}figure{margin:1em 0}"
    "figure img{max-width:100%;border:1px solid #ddd}figcaption{color:#555;font-size:.9em}"
    "details{margin:.4em 0}summary{cursor:pointer;font-weight:bold}";

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string fmt_time(double t_s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", t_s);
  return buf;
}

// One-line rendering of any JSON value.
std::string compact(const YAML::Node& node) {
  if (!node || node.IsNull()) return "null";
  if (node.IsScalar()) return node.Scalar();
  std::string out;
  if (node.IsSequence()) {
    out = "[";
    bool first = true;
    for (const auto& e : node) out += (first ? "" : ", ") + compact(e), first = false;
    return out + "]";
  }
  out = "{";
  bool first = true;
  for (const auto& kv : node)
    out += (first ? "" : ", ") + kv.first.Scalar() + ": " + compact(kv.second), first = false;
  return out + "}";
}

bool is_sequence_of_maps(const YAML::Node& node) {
  if (!node.IsSequence() || node.size() == 0) return false;
  return std::all_of(node.begin(), node.end(), [](const YAML::Node& n) { return n.IsMap(); });
}

// A table for a map (key | value) or a list of maps (one row each); compact text otherwise.
std::string render(const YAML::Node& node) {
  std::ostringstream h;
  if (node.IsMap()) {
    h << "<table>";
    for (const auto& kv : node) {
      h << "<tr><th>" << html_escape(kv.first.Scalar()) << "</th><td>";
      if (kv.second.IsMap() || is_sequence_of_maps(kv.second)) h << render(kv.second);
      else h << html_escape(compact(kv.second));
      h << "</td></tr>";
    }
    h << "</table>";
  } else if (is_sequence_of_maps(node)) {
    std::vector<std::string> keys;
    for (const auto& row : node)
      for (const auto& kv : row)
        if (std::find(keys.begin(), keys.end(), kv.first.Scalar()) == keys.end())
          keys.push_back(kv.first.Scalar());
    h << "<table><tr>";
    for (const auto& k : keys) h << "<th>" << html_escape(k) << "</th>";
    h << "</tr>";
    for (const auto& row : node) {
      h << "<tr>";
      for (const auto& k : keys) h << "<td>" << (row[k] ? html_escape(compact(row[k])) : "") << "</td>";
      h << "</tr>";
    }
    h << "</table>";
  } else {
    h << "<p>" << html_escape(compact(node)) << "</p>";
  }
  return h.str();
}

// Sensors: label, plugin, sigma (also from the sensor's "config"), interval, windows, counts.
std::string sensors_table(const YAML::Node& sensors) {
  if (!is_sequence_of_maps(sensors)) return render(sensors);
  YAML::Node rows(YAML::NodeType::Sequence);
  for (const auto& sensor : sensors) {
    YAML::Node row(YAML::NodeType::Map);
    const YAML::Node config = sensor["config"];
    for (const char* key : {"label", "plugin", "sigma", "interval", "active", "updates", "skipped"}) {
      if (sensor[key]) row[key] = sensor[key];
      else if (config && config.IsMap() && config[key]) row[key] = config[key];
    }
    for (const auto& kv : sensor)  // anything else, but not the raw config again
      if (!row[kv.first.Scalar()] && kv.first.Scalar() != "config") row[kv.first.Scalar()] = kv.second;
    rows.push_back(row);
  }
  return render(rows);
}

// IMU fields in SI with the customary datasheet units beside them.
std::string imu_table(const YAML::Node& imu) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kDeg = 180.0 / kPi;
  struct Customary {
    const char* field;
    const char* unit;
    double per_si;
  };
  static const Customary customary[] = {
      {"accel_random_walk_sigma", "m/s/√h", 60.0},
      {"gyro_random_walk_sigma", "°/√h", kDeg * 60.0},
      {"accel_bias_sigma", "µg", 1e6 / 9.80665},
      {"gyro_bias_sigma", "°/h", kDeg * 3600.0},
      {"accel_bias_tau", "s", 1.0},
      {"gyro_bias_tau", "s", 1.0}};
  std::ostringstream h;
  h << "<table><tr><th>field</th><th>value (SI)</th><th>value</th></tr>";
  for (const auto& kv : imu) {
    const std::string field = kv.first.Scalar();
    h << "<tr><th>" << html_escape(field) << "</th><td>" << html_escape(compact(kv.second))
      << "</td><td>";
    for (const auto& c : customary) {
      if (field != c.field) continue;
      std::string converted;
      auto add = [&](const YAML::Node& n) {
        try {
          converted += (converted.empty() ? "" : ", ") + fmt(n.as<double>() * c.per_si);
        } catch (const YAML::Exception&) {
          converted += (converted.empty() ? "" : ", ") + std::string("?");
        }
      };
      if (kv.second.IsScalar()) add(kv.second);
      else if (kv.second.IsSequence())
        for (const auto& e : kv.second) add(e);
      h << html_escape(converted) << " " << html_escape(c.unit);
    }
    h << "</td></tr>";
  }
  h << "</table>";
  return h.str();
}

struct SigmaSeries {
  const std::vector<double>* t = nullptr;
  const std::vector<double>* sigma = nullptr;
};

SigmaSeries sigma_of(const RunData& run, const std::string& state) {
  if (run.covariance) return {&run.covariance->at("t"), &run.covariance->at(state)};
  return {&run.monte_carlo->at("t"), &run.monte_carlo->at(state + kSigmaSuffix)};
}

double final_of(const std::vector<double>& v) { return v.back(); }
double max_of(const std::vector<double>& v) {
  double m = -INFINITY;
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, x);
  return m;
}

std::string head(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"/><title>" +
         html_escape(title) + "</title><style>" + kStyle + "</style></head><body>\n";
}

std::string figures_html(const std::vector<HtmlFigure>& figures, PlotFormat format) {
  const std::string mime = format == PlotFormat::png ? "image/png" : "image/svg+xml";
  std::ostringstream h;
  h << "<h2>Figures</h2>\n";
  for (const auto& f : figures) {
    h << "<figure id=\"" << html_escape(f.file.stem().string()) << "\"><img alt=\""
      << html_escape(f.caption) << "\" src=\"data:" << mime << ";base64,"
      << base64(read_file(f.file)) << "\"/><figcaption>" << html_escape(f.caption) << " ("
      << html_escape(f.file.filename().string()) << ")</figcaption></figure>\n";
  }
  return h.str();
}

// Final and maximum 3σ of the given states, one row per state, columns per run.
std::string key_numbers(const std::vector<const RunData*>& runs,
                        const std::vector<std::string>& states) {
  std::ostringstream h;
  h << "<table><tr><th>state</th>";
  for (const auto* r : runs) {
    const std::string n = runs.size() > 1 ? " — " + r->name : "";
    h << "<th>final 3σ" << html_escape(n) << "</th><th>max 3σ" << html_escape(n) << "</th>";
  }
  h << "</tr>";
  for (const auto& state : states) {
    const Unit unit = unit_for_state(split_state(state).second);
    h << "<tr><td>" << html_escape(state) << " [" << html_escape(unit.symbol) << "]</td>";
    for (const auto* r : runs) {
      const auto s = sigma_of(*r, state);
      h << "<td class=\"num\">" << fmt(3.0 * final_of(*s.sigma) * unit.per_si)
        << "</td><td class=\"num\">" << fmt(3.0 * max_of(*s.sigma) * unit.per_si) << "</td>";
    }
    h << "</tr>";
  }
  h << "</table>\n";
  return h.str();
}

std::vector<std::string> position_states(const std::vector<std::string>& states) {
  std::vector<std::string> out;
  std::copy_if(states.begin(), states.end(), std::back_inserter(out), [](const std::string& s) {
    return state_group(split_state(s).second) == "pos";
  });
  return out;
}

}  // namespace

std::string run_report_html(const RunData& run, const std::vector<HtmlFigure>& figures,
                            PlotFormat format) {
  std::ostringstream h;
  h << head("pntfuse — " + run.name);
  h << "<h1>" << html_escape(run.name) << "</h1>\n<p>Mode: <b>" << html_escape(run.mode)
    << "</b>; time " << fmt_time(run.t_begin_s) << " s to " << fmt_time(run.t_end_s) << " s; output "
    << "directory <code>" << html_escape(run.dir.string()) << "</code>.";
  if (run.monte_carlo)
    h << " Monte Carlo: " << run.runs_available << " runs stored, " << run.runs.size()
      << " drawn.";
  h << "</p>\n";

  const YAML::Node& s = run.summary;
  if (s && s.IsMap()) {
    h << "<h2>Scenario</h2>\n<table>";
    for (const auto& kv : s)
      if (kv.second.IsScalar())
        h << "<tr><th>" << html_escape(kv.first.Scalar()) << "</th><td>"
          << html_escape(kv.second.Scalar()) << "</td></tr>";
    h << "</table>\n";
    if (s["sensors"] && !s["sensors"].IsScalar())
      h << "<h2>Sensors</h2>\n" << sensors_table(s["sensors"]) << "\n";
    // The IMU model: top-level "imu", or per INS block in "state_blocks".
    if (s["imu"] && s["imu"].IsMap()) h << "<h2>IMU</h2>\n" << imu_table(s["imu"]) << "\n";
    if (s["state_blocks"] && s["state_blocks"].IsSequence())
      for (const auto& b : s["state_blocks"])
        if (b.IsMap() && b["imu"] && b["imu"].IsMap())
          h << "<h2>IMU (" << html_escape(compact(b["label"])) << ")</h2>\n"
            << imu_table(b["imu"]) << "\n";
    if (s["outages"] && !s["outages"].IsScalar())
      h << "<h2>Outages</h2>\n" << render(s["outages"]) << "\n";
  } else {
    h << "<p>No summary.json in the output directory.</p>\n";
  }

  const auto pos = position_states(run.states);
  h << "<h2>Key numbers</h2>\n";
  if (!pos.empty()) h << key_numbers({&run}, pos);
  h << "<details><summary>All states (" << run.states.size() << ")</summary>"
    << key_numbers({&run}, run.states) << "</details>\n";
  if (run.monte_carlo) {
    h << "<details><summary>Monte Carlo ensemble: final 3σ of the error vs filter</summary>"
      << "<table><tr><th>state</th><th>ensemble final 3σ</th><th>filter final 3σ</th>"
      << "<th>ratio</th></tr>";
    for (const auto& state : run.states) {
      const Unit unit = unit_for_state(split_state(state).second);
      const double e = run.monte_carlo->at(state + kStdSuffix).back();
      const double f = run.monte_carlo->at(state + kSigmaSuffix).back();
      h << "<tr><td>" << html_escape(state) << " [" << html_escape(unit.symbol)
        << "]</td><td class=\"num\">" << fmt(3 * e * unit.per_si) << "</td><td class=\"num\">"
        << fmt(3 * f * unit.per_si) << "</td><td class=\"num\">" << (f > 0 ? fmt(e / f) : "–")
        << "</td></tr>";
    }
    h << "</table></details>\n";
  }
  if (s && s.IsMap()) {
    for (const auto& kv : s) {
      const std::string key = kv.first.Scalar();
      if (kv.second.IsScalar() || key == "sensors" || key == "imu" || key == "outages") continue;
      h << "<details><summary>" << html_escape(key) << "</summary>" << render(kv.second)
        << "</details>\n";
    }
  }
  h << figures_html(figures, format);
  h << "</body></html>\n";
  return h.str();
}

std::string compare_report_html(const std::vector<RunData>& runs,
                                const std::vector<std::string>& states,
                                const std::vector<HtmlFigure>& figures, PlotFormat format) {
  std::ostringstream h;
  std::string title = "pntfuse comparison —";
  for (const auto& r : runs) title += " " + r.name;
  h << head(title);
  h << "<h1>Comparison of " << runs.size() << " runs</h1>\n<table><tr><th>scenario</th>"
    << "<th>mode</th><th>directory</th><th>time [s]</th></tr>";
  for (const auto& r : runs)
    h << "<tr><td>" << html_escape(r.name) << "</td><td>" << html_escape(r.mode)
      << "</td><td><code>" << html_escape(r.dir.string()) << "</code></td><td>"
      << fmt_time(r.t_begin_s) << " – " << fmt_time(r.t_end_s) << "</td></tr>";
  h << "</table>\n";
  std::vector<const RunData*> ptrs;
  for (const auto& r : runs) ptrs.push_back(&r);
  const auto pos = position_states(states);
  h << "<h2>Key numbers</h2>\n" << key_numbers(ptrs, pos.empty() ? states : pos);
  h << figures_html(figures, format);
  h << "</body></html>\n";
  return h.str();
}

namespace {

// A CSV file of the study directory as an HTML table (nothing when it is absent).
std::string csv_table(const fs::path& file, const std::string& heading) {
  if (!fs::exists(file)) return "";
  const auto rows = read_text_csv(file);
  std::ostringstream h;
  h << "<h2>" << html_escape(heading) << " (<code>" << html_escape(file.filename().string()) << "</code>)</h2>\n<table>";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    h << "<tr>";
    for (const std::string& cell : rows[r]) h << (r == 0 ? "<th>" : "<td>") << html_escape(cell) << (r == 0 ? "</th>" : "</td>");
    h << "</tr>";
  }
  h << "</table>\n";
  return h.str();
}

}  // namespace

std::string study_report_html(const fs::path& dir, const YAML::Node& study, const std::vector<HtmlFigure>& figures,
                              PlotFormat format) {
  const std::string name = study["name"] ? study["name"].as<std::string>() : dir.filename().string();
  std::ostringstream h;
  h << head("pntfuse study — " + name);
  h << "<h1>" << html_escape(name) << "</h1>\n<p>Study file <code>" << html_escape(compact(study["study_file"]))
    << "</code>, base <code>" << html_escape(compact(study["base"])) << "</code>: " << html_escape(compact(study["cases"]))
    << " cases (" << html_escape(compact(study["ran"])) << " run, " << html_escape(compact(study["reused"]))
    << " reused, " << html_escape(compact(study["failed"])) << " failed, " << html_escape(compact(study["not_run"]))
    << " not run)" << (study["partial"] && study["partial"].as<bool>() ? "; <b>partial</b>" : "") << ".</p>\n";
  h << csv_table(dir / "study.csv", "Cases") << csv_table(dir / "search.csv", "Requirement search")
    << csv_table(dir / "sensitivity.csv", "Sensitivity");
  h << figures_html(figures, format);
  h << "</body></html>\n";
  return h.str();
}

}  // namespace pntfuse::runtime::report_detail
