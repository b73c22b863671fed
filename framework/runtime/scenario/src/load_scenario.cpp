#include "overrides.hpp"

#include <pntfuse/runtime/scenario.hpp>

#include <pntfuse/internal/config_node.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>

namespace pntfuse::runtime {

namespace fs = std::filesystem;

const char* to_string(Mode mode) { return mode == Mode::covariance ? "covariance" : "monte_carlo"; }

namespace {

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// Optional section: the child map, or nullopt when absent. A present non-map is an error.
std::optional<ConfigNode> section(const ConfigNode& parent, const std::string& key) {
  if (!parent.has(key)) {
    ConfigNodeAccess::mark_used(parent, key);  // an explicitly empty section (`key:` / `key: ~`) is fine
    return std::nullopt;
  }
  ConfigNode node = parent.child(key);
  if (!node.is_map()) parent.fail(key, "expected a map");
  return node;
}

long integer_at_least(const ConfigNode& node, const std::string& key, long default_value, long min) {
  const long v = node.integer(key, default_value);
  if (v < min)
    node.fail(key, "expected an integer >= " + std::to_string(min) + ", got " + std::to_string(v));
  return v;
}

std::string one_of(const ConfigNode& node, const std::string& key, const std::string& default_value,
                   const std::vector<std::string>& allowed) {
  const std::string v = node.string(key, default_value);
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
    node.fail(key, "expected one of " + join(allowed) + ", got '" + v + "'");
  return v;
}

// Labels name output columns ("<label>.<state>"), so they stay simple identifiers.
std::string read_label(const ConfigNode& entry, const std::string& plugin) {
  const std::string label = entry.string("label", plugin);
  const bool ok = !label.empty() && std::all_of(label.begin(), label.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-';
  });
  if (!ok) entry.fail("label", "expected a label of letters, digits, '_' or '-', got '" + label + "'");
  return label;
}

void read_trajectory(const ConfigNode& root, Scenario& s) {
  const ConfigNode node = root.child("trajectory");
  if (!node.is_map()) root.fail("trajectory", "expected a map with at least `file`");
  s.trajectory.node = node;
  s.trajectory.file = node.path("file");
  if (node.has("start")) s.trajectory.start_s = node.non_negative("start");
  if (node.has("duration")) s.trajectory.duration_s = node.positive("duration");
  if (const auto columns = section(node, "columns")) s.trajectory.columns = column_mapping_from_config(*columns);
  if (const auto smoothing = section(node, "smoothing")) s.trajectory.smoothing = smoothing_from_config(*smoothing);
}

void read_fusion(const ConfigNode& root, Scenario& s) {
  const auto fusion = section(root, "fusion");
  if (!fusion) return;
  s.fusion.strategy = fusion->string("strategy", s.fusion.strategy);
  if (const auto feedback = section(*fusion, "feedback")) {
    s.fusion.feedback.enabled = feedback->boolean("enabled", s.fusion.feedback.enabled);
    s.fusion.feedback.interval_s = feedback->non_negative("interval", s.fusion.feedback.interval_s);
  }
  if (fusion->has("options")) {
    ConfigNode options = fusion->child("options");
    if (!options.is_map()) fusion->fail("options", "expected a map of strategy options");
    s.fusion.options = options;
  }
}

std::vector<TimeWindow> read_windows(const ConfigNode& entry) {
  std::vector<TimeWindow> windows;
  if (!entry.has("active")) return windows;
  const ConfigNode list = entry.child("active");
  if (!list.is_sequence() || list.size() == 0)
    entry.fail("active", "expected a non-empty list of windows [{from: t0, to: t1}, ...]");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const ConfigNode w = list.element(i);
    if (!w.is_map()) throw ConfigError(w.location(), w.key_path(), "expected a window {from: t0, to: t1}");
    TimeWindow window{w.non_negative("from"), w.number("to")};
    if (!(window.to_s > window.from_s))
      w.fail("to", "expected to > from (" + std::to_string(window.from_s) + "), got " +
                       std::to_string(window.to_s));
    if (!windows.empty() && window.from_s < windows.back().to_s)
      w.fail("from", "windows must be in increasing time order without overlap; this one starts at " +
                         std::to_string(window.from_s) + ", before the previous one ends (" +
                         std::to_string(windows.back().to_s) + ")");
    windows.push_back(window);
  }
  return windows;
}

// The list under `key` (required non-empty for state blocks, optional for measurements).
std::optional<ConfigNode> plugin_list(const ConfigNode& root, const std::string& key, bool required) {
  if (!root.has(key)) {
    if (required) root.fail(key, "missing required key (a list of plugin entries)");
    ConfigNodeAccess::mark_used(root, key);
    return std::nullopt;
  }
  ConfigNode list = root.child(key);
  if (!list.is_sequence() || (required && list.size() == 0))
    root.fail(key, required ? "expected a non-empty list of plugin entries" : "expected a list of plugin entries");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const ConfigNode e = list.element(i);
    if (!e.is_map()) throw ConfigError(e.location(), e.key_path(), "expected a map with `plugin:`");
  }
  return list;
}

void check_unique_labels(const Scenario& s) {
  std::map<std::string, const ConfigNode*> seen;
  const auto check = [&](const std::string& label, const ConfigNode& node) {
    const auto [it, inserted] = seen.emplace(label, &node);
    if (!inserted)
      node.fail(node.has("label") ? "label" : "plugin",
                "duplicate label '" + label + "' (also used by " + it->second->key_path() + " at " +
                    it->second->location() + "); give each entry its own `label:`");
  };
  for (const StateBlockEntry& b : s.state_blocks) check(b.label, b.node);
  for (const MeasurementEntry& m : s.measurements) check(m.label, m.node);
}

YAML::Node read_document(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string(), "", "cannot open scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw ConfigError(detail::mark_text(file.string(), e.mark), "", e.msg);
  }
  if (!root.IsMap()) throw ConfigError(file.string(), "", "expected a map of scenario keys (see docs/scenario.md)");
  detail::reject_duplicate_keys(root, file.string());
  return root;
}

}  // namespace

Scenario load_scenario(const fs::path& file, const std::vector<std::string>& overrides) {
  YAML::Node yaml = read_document(file);
  for (const std::string& o : overrides) detail::apply_override(yaml, o, file.string());
  const ConfigNode root = ConfigNodeAccess::make(yaml, file.string(), file.parent_path(), "", nullptr);

  Scenario s;
  s.file = file;
  s.document = root;
  s.name = root.string("name", file.stem().string());
  if (s.name.empty()) root.fail("name", "expected a non-empty name");
  s.mode = one_of(root, "mode", "covariance", {"covariance", "monte_carlo"}) == "covariance"
               ? Mode::covariance
               : Mode::monte_carlo;

  if (root.has("plugin_paths")) {
    const ConfigNode paths = root.child("plugin_paths");
    if (!paths.is_sequence()) root.fail("plugin_paths", "expected a list of directories");
    for (std::size_t i = 0; i < paths.size(); ++i) {
      const fs::path p(paths.element(i).as_string());
      s.plugin_paths.push_back(p.is_absolute() ? p : (file.parent_path() / p).lexically_normal());
    }
  } else {
    ConfigNodeAccess::mark_used(root, "plugin_paths");
  }

  read_trajectory(root, s);
  if (const auto propagation = section(root, "propagation"))
    s.propagation_dt_s = propagation->positive("dt", s.propagation_dt_s);
  read_fusion(root, s);

  if (const auto blocks = plugin_list(root, "state_blocks", true)) {
    for (std::size_t i = 0; i < blocks->size(); ++i) {
      const ConfigNode e = blocks->element(i);
      const std::string plugin = e.string("plugin");
      s.state_blocks.push_back({plugin, read_label(e, plugin), e});
    }
  }
  if (const auto list = plugin_list(root, "measurements", false)) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const ConfigNode e = list->element(i);
      const std::string plugin = e.string("plugin");
      MeasurementEntry m{plugin, read_label(e, plugin), e.positive("interval", 1.0), read_windows(e), e};
      s.measurements.push_back(std::move(m));
    }
  }
  check_unique_labels(s);

  if (const auto mc = section(root, "monte_carlo")) {
    s.monte_carlo.runs = integer_at_least(*mc, "runs", s.monte_carlo.runs, 1);
    s.monte_carlo.seed = static_cast<std::uint64_t>(integer_at_least(*mc, "seed", static_cast<long>(s.monte_carlo.seed), 0));
    s.monte_carlo.imu_rate_hz = mc->positive("imu_rate", s.monte_carlo.imu_rate_hz);
    s.monte_carlo.saved_runs = integer_at_least(*mc, "saved_runs", s.monte_carlo.saved_runs, 0);
    s.monte_carlo.threads = static_cast<int>(integer_at_least(*mc, "threads", s.monte_carlo.threads, 0));
  }

  s.output.dir = (file.parent_path() / "out" / s.name).lexically_normal();
  if (const auto output = section(root, "output")) {
    if (output->has("dir")) s.output.dir = output->path("dir");
    s.output.plots = output->boolean("plots", s.output.plots);
    s.output.plot_format = one_of(*output, "plot_format", s.output.plot_format, {"png", "svg"});
  }
  s.error_budget = root.boolean("error_budget", s.error_budget);
  return s;
}

void check_trajectory_span(const Scenario& s, double file_start_s, double file_end_s) {
  if (!s.trajectory.node) return;
  const ConfigNode& node = *s.trajectory.node;
  const double length_s = file_end_s - file_start_s;
  const double start_s = s.trajectory.start_s.value_or(0.0);
  if (start_s >= length_s)
    node.fail("start", "expected a start before the end of " + s.trajectory.file.string() + " (it spans " +
                           std::to_string(length_s) + " s)");
  if (s.trajectory.duration_s && start_s + *s.trajectory.duration_s > length_s + 1e-9)
    node.fail("duration", "start + duration = " + std::to_string(start_s + *s.trajectory.duration_s) +
                              " s exceeds the " + std::to_string(length_s) + " s of " +
                              s.trajectory.file.string());
}

}  // namespace pntfuse::runtime
