#include "study_internal.hpp"

#include <pntfuse/internal/config_node.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>

namespace pntfuse::runtime {

namespace fs = std::filesystem;

std::string number_text(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

namespace {

bool is_number(const ConfigNode& node) {
  double v = 0.0;
  const YAML::Node& y = ConfigNodeAccess::impl(node).node;
  return y.IsScalar() && y.Tag() != "!" && YAML::convert<double>::decode(y, v) && std::isfinite(v);
}

bool identifier(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
}

// Evenly spaced (or, with log, geometrically spaced) values, both ends exact.
std::vector<double> range_values(const ConfigNode& range) {
  const double from = range.number("from");
  const double to = range.number("to");
  const long steps = range.integer("steps");
  const bool log = range.boolean("log", false);
  if (steps < 2 || steps > 100000) range.fail("steps", "expected an integer from 2 to 100000");
  if (log && !(from > 0.0 && to > 0.0)) range.fail(from > 0.0 ? "to" : "from", "expected a number > 0 with log: true");
  std::vector<double> out;
  for (long k = 0; k < steps; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(steps - 1);
    double v = log ? std::exp(std::log(from) + f * (std::log(to) - std::log(from))) : from + f * (to - from);
    if (k == 0) v = from;
    if (k == steps - 1) v = to;
    out.push_back(v);
  }
  return out;
}

StudyAxis read_axis(const ConfigNode& entry) {
  StudyAxis axis;
  axis.key_path = entry.key_path();
  if (!entry.is_map()) throw ConfigError(entry.location(), entry.key_path(), "expected {key, values}, {key, range} or {sensors}");
  if (entry.has("sensors")) {
    axis.location = entry.location("sensors");
    const ConfigNode sensors = entry.child("sensors");
    if (!sensors.is_map() || sensors.keys().empty())
      entry.fail("sensors", "expected a map pairing name -> list of measurement labels");
    for (const std::string& name : sensors.keys()) {
      if (!identifier(name)) sensors.fail(name, "expected a pairing name of letters, digits, '_' or '-'");
      const ConfigNode labels = sensors.child(name);
      if (!labels.is_sequence()) sensors.fail(name, "expected a list of measurement labels");
      std::vector<std::string> kept;
      for (std::size_t i = 0; i < labels.size(); ++i) kept.push_back(labels.element(i).as_string());
      axis.values.push_back(name);
      axis.value_locations.push_back(sensors.location(name));
      axis.pairings.push_back(kept);
    }
    return axis;
  }
  axis.key = entry.string("key");
  axis.location = entry.location("key");
  if (axis.key.empty() || axis.key.find('=') != std::string::npos) entry.fail("key", "expected a key path such as measurements[gps].sigma");
  if (entry.has("values") == entry.has("range")) entry.fail("key", "expected exactly one of `values` or `range`");
  if (entry.has("values")) {
    const ConfigNode values = entry.child("values");
    if (!values.is_sequence() || values.size() == 0) entry.fail("values", "expected a non-empty list of values");
    axis.numeric = true;
    for (std::size_t i = 0; i < values.size(); ++i) {
      const ConfigNode v = values.element(i);
      mark_all_read(v);
      axis.numeric = axis.numeric && is_number(v);
      axis.values.push_back(flow_text(v));
      axis.value_locations.push_back(v.location());
    }
    return axis;
  }
  const ConfigNode range = entry.child("range");
  if (!range.is_map()) entry.fail("range", "expected {from, to, steps} (log: true for geometric steps)");
  axis.numeric = true;
  axis.from_range = true;
  axis.log = range.boolean("log", false);
  for (const double v : range_values(range)) {
    axis.values.push_back(number_text(v));
    axis.value_locations.push_back(range.location());
  }
  return axis;
}

// A window end: a number of seconds, or `end`.
std::optional<double> time_or_end(const ConfigNode& list, std::size_t i) {
  const ConfigNode e = list.element(i);
  if (e.is_scalar() && e.as_string() == "end") return std::nullopt;
  if (!is_number(e)) throw ConfigError(e.location(), e.key_path(), "expected a time in s (after the truth file's first sample) or `end`");
  return e.as_number();
}

StudyMetric read_metric(const ConfigNode& node) {
  if (!node.is_map()) throw ConfigError(node.location(), node.key_path(), "expected {name, quantity, <reducer>}");
  StudyMetric m;
  m.location = node.location();
  m.key_path = node.key_path();
  m.name = node.string("name");
  if (!identifier(m.name)) node.fail("name", "expected a metric name of letters, digits, '_' or '-'");
  m.quantity = node.string("quantity");
  m.scale = node.number("scale", 1.0);
  const std::string source = node.string("source", "ensemble");
  if (source != "ensemble" && source != "filter") node.fail("source", "expected ensemble or filter, got '" + source + "'");
  m.source = source == "filter" ? MetricSource::filter : MetricSource::ensemble;
  if (!(m.scale > 0.0)) node.fail("scale", "expected a number > 0");
  static const std::vector<std::pair<std::string, Reducer>> windows = {
      {"max_between", Reducer::max}, {"min_between", Reducer::min}, {"rms_between", Reducer::rms},
      {"mean_between", Reducer::mean}};
  std::vector<std::string> given;
  for (const char* k : {"at", "max_between", "min_between", "rms_between", "mean_between", "first_exceeds"})
    if (node.has(k)) given.push_back(k);
  if (given.size() != 1)
    node.fail(given.empty() ? "name" : given[1],
              "expected exactly one reducer: at, max_between, min_between, rms_between, mean_between or first_exceeds");
  const std::string& reducer = given.front();
  if (reducer == "at") {
    m.reducer = Reducer::at;
    const ConfigNode at = node.child("at");
    if (at.is_scalar() && at.as_string() == "end") {
      m.at_end = true;
    } else {
      if (!is_number(at)) node.fail("at", "expected a time in s (after the truth file's first sample) or `end`");
      m.from_s = at.as_number();
    }
  } else if (reducer == "first_exceeds") {
    m.reducer = Reducer::first_exceeds;
    m.threshold = node.number("first_exceeds");
  } else {
    m.reducer = std::find_if(windows.begin(), windows.end(), [&](const auto& w) { return w.first == reducer; })->second;
    const ConfigNode window = node.child(reducer);
    if (!window.is_sequence() || window.size() != 2) node.fail(reducer, "expected [from, to] (to may be `end`)");
    const std::optional<double> from = time_or_end(window, 0);
    if (!from) node.fail(reducer, "expected a start time in s, not `end`");
    m.from_s = *from;
    m.to_s = time_or_end(window, 1);
    if (m.to_s && !(*m.to_s >= m.from_s)) node.fail(reducer, "expected from <= to");
  }
  m.spec_text = m.name + ":" + m.quantity + ":" + reducer + ":" + number_text(m.from_s) + ":" +
                (m.to_s ? number_text(*m.to_s) : "end") + ":" + (m.at_end ? "end" : "") + ":" +
                number_text(m.threshold) + ":" + number_text(m.scale) + ":" + source;
  return m;
}

}  // namespace

bool is_study_file(const fs::path& file) {
  try {
    const YAML::Node root = YAML::Load(read_scenario_text(file));  // its checks first: a FIFO would block
    return root.IsMap() && root["base"];
  } catch (const std::exception&) {
    return false;  // the scenario path reports what is wrong with it
  }
}

Study load_study(const fs::path& file, const std::vector<std::string>& overrides) {
  const ConfigNode root = parse_config(read_scenario_text(file), file.string());
  if (!root.is_map()) throw ConfigError(file.string(), "", "expected a map of study keys (docs/studies.md)");
  Study s;
  s.file = file;
  s.name = root.string("name", file.stem().string());
  if (!identifier(s.name)) root.fail("name", "expected a name of letters, digits, '_' or '-'");
  s.base = root.path("base");
  s.base_location = root.location("base");
  if (root.has("set")) {
    const ConfigNode set = root.child("set");
    if (!set.is_map()) root.fail("set", "expected a map key.path -> value applied to every case");
    for (const std::string& key : set.keys()) {
      const ConfigNode value = set.child(key);
      mark_all_read(value);
      s.set.push_back(key + "=" + flow_text(value));
    }
  }
  s.set.insert(s.set.end(), overrides.begin(), overrides.end());
  const std::string combine = root.string("combine", "grid");
  if (combine != "grid" && combine != "zip") root.fail("combine", "expected grid or zip, got '" + combine + "'");
  s.zip = combine == "zip";
  if (root.has("vary")) {
    const ConfigNode vary = root.child("vary");
    if (!vary.is_sequence()) root.fail("vary", "expected a list of {key, values}, {key, range} or {sensors}");
    std::set<std::string> keys;
    for (std::size_t i = 0; i < vary.size(); ++i) {
      s.vary.push_back(read_axis(vary.element(i)));
      if (!keys.insert(s.vary.back().column()).second)
        throw ConfigError(s.vary.back().location, s.vary.back().key_path, "'" + s.vary.back().column() + "' varies twice");
    }
    if (s.zip)
      for (const StudyAxis& a : s.vary)
        if (a.values.size() != s.vary.front().values.size())
          throw ConfigError(a.location, a.key_path, "combine: zip needs the same number of values in every vary entry (" +
                                                        std::to_string(s.vary.front().values.size()) + " in vary[0], " +
                                                        std::to_string(a.values.size()) + " here)");
  }
  const ConfigNode metrics = root.child("metrics");
  if (!metrics.is_sequence() || metrics.size() == 0) root.fail("metrics", "expected a non-empty list of metrics");
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    s.metrics.push_back(read_metric(metrics.element(i)));
    for (std::size_t j = 0; j + 1 < s.metrics.size(); ++j)
      if (s.metrics[j].name == s.metrics.back().name)
        metrics.element(i).fail("name", "metric '" + s.metrics.back().name + "' is defined twice");
    for (const StudyAxis& a : s.vary)
      if (a.column() == s.metrics.back().name) metrics.element(i).fail("name", "a metric cannot be named like a varied key");
  }
  if (root.has("requirements")) {
    const ConfigNode list = root.child("requirements");
    if (!list.is_sequence()) root.fail("requirements", "expected a list of {metric, max} or {metric, min}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const ConfigNode r = list.element(i);
      if (!r.is_map()) throw ConfigError(r.location(), r.key_path(), "expected {metric, max} or {metric, min}");
      StudyRequirement req;
      const std::string metric = r.string("metric");
      std::vector<std::string> names;
      for (const StudyMetric& m : s.metrics) names.push_back(m.name);
      const auto it = std::find(names.begin(), names.end(), metric);
      if (it == names.end()) {
        const std::string guess = closest_word(metric, names);
        r.fail("metric", "no metric '" + metric + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)"));
      }
      req.metric = static_cast<std::size_t>(it - names.begin());
      for (const StudyRequirement& other : s.requirements)
        if (other.metric == req.metric) r.fail("metric", "'" + metric + "' has a requirement already; give `max` and `min` in one");
      if (r.has("max")) req.max = r.number("max");
      if (r.has("min")) req.min = r.number("min");
      if (!req.max && !req.min) r.fail("metric", "expected `max`, `min` or both");
      s.requirements.push_back(req);
    }
  }
  if (root.has("search")) {
    const ConfigNode node = root.child("search");
    if (!node.is_map()) root.fail("search", "expected {key, range: [lo, hi], tolerance, log, direction}");
    StudySearch search;
    search.location = node.location();
    search.key = node.string("key");
    const std::vector<double> range = node.numbers("range");
    if (range.size() != 2 || !(range[0] < range[1])) node.fail("range", "expected [lo, hi] with lo < hi");
    search.from = range[0];
    search.to = range[1];
    search.log = node.boolean("log", false);
    if (search.log && !(search.from > 0.0)) node.fail("range", "expected lo > 0 with log: true");
    search.tolerance = node.positive("tolerance", search.tolerance);
    const std::string direction = node.string("direction", "largest");
    if (direction != "largest" && direction != "smallest") node.fail("direction", "expected largest or smallest");
    search.largest = direction == "largest";
    if (s.requirements.empty()) root.fail("search", "a search needs `requirements` to meet");
    for (const StudyAxis& a : s.vary)
      if (a.key == search.key) node.fail("key", "'" + search.key + "' is also varied; search it or vary it");
    s.search = search;
  }
  if (root.has("sensitivity")) {
    const ConfigNode node = root.child("sensitivity");
    if (!node.is_map()) root.fail("sensitivity", "expected {keys: [...], relative_step}");
    StudySensitivity sens;
    sens.location = node.location();
    const ConfigNode keys = node.child("keys");
    if (!keys.is_sequence() || keys.size() == 0) node.fail("keys", "expected a non-empty list of key paths");
    for (std::size_t i = 0; i < keys.size(); ++i) {
      sens.keys.push_back(keys.element(i).as_string());
      sens.key_locations.push_back(keys.element(i).location());
    }
    sens.relative_step = node.positive("relative_step", sens.relative_step);
    if (!(sens.relative_step < 0.5)) node.fail("relative_step", "expected a number in (0, 0.5)");
    s.sensitivity = sens;
  }
  s.output_dir = (file.parent_path() / "out" / s.name).lexically_normal();
  s.output_location = root.location("name");
  s.output_key = "name";
  if (root.has("output")) {
    const ConfigNode output = root.child("output");
    if (!output.is_map()) root.fail("output", "expected a map {dir, cases, case_plots, plots}");
    if (output.has("dir")) {
      s.output_dir = output.path("dir");
      s.output_location = output.location("dir");
      s.output_key = "output.dir";
    }
    if (output.has("cases")) s.case_outputs = output.boolean("cases");
    s.case_plots = output.boolean("case_plots", false);
    s.plots = output.boolean("plots", true);
  }
  reject_unknown_keys(root);
  return s;
}

std::vector<StudyCase> expand_cases(const Study& study) {
  std::size_t count = study.vary.empty() ? 1 : (study.zip ? study.vary.front().values.size() : 1);
  if (!study.zip)
    for (const StudyAxis& a : study.vary) count *= a.values.size();
  const std::size_t width = std::max<std::size_t>(3, std::to_string(count).size());
  std::vector<StudyCase> cases;
  for (std::size_t c = 0; c < count; ++c) {
    StudyCase k;
    const std::string number = std::to_string(c + 1);
    k.id = std::string(width - number.size(), '0') + number;
    k.overrides = study.set;
    k.value_index.resize(study.vary.size());
    std::size_t rest = c;  // grid: the last axis varies fastest
    for (std::size_t a = study.vary.size(); a-- > 0;) {
      const StudyAxis& axis = study.vary[a];
      k.value_index[a] = study.zip ? c : rest % axis.values.size();
      if (!study.zip) rest /= axis.values.size();
    }
    for (std::size_t a = 0; a < study.vary.size(); ++a) {
      const StudyAxis& axis = study.vary[a];
      if (axis.is_sensors())
        k.sensors = &axis.pairings[k.value_index[a]];
      else
        k.overrides.push_back(axis.key + "=" + axis.values[k.value_index[a]]);
    }
    cases.push_back(std::move(k));
  }
  return cases;
}

}  // namespace pntfuse::runtime
