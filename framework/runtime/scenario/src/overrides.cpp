#include "overrides.hpp"

#include <pntfuse/config.hpp>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <set>

namespace pntfuse::runtime::detail {

namespace {

// A map key, a list index ([2]) or a list entry by its label ([gps]: the entry whose `label`,
// or without one whose `plugin`, is gps).
struct Segment {
  bool is_index = false;
  std::string key;  // the map key, or the label of an [label] segment
  std::size_t index = 0;
  bool is_label = false;
};

bool label_char(unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; }

std::vector<Segment> parse_path(const std::string& path, const std::string& where) {
  std::vector<Segment> out;
  std::size_t i = 0;
  const auto bad = [&](const std::string& why) -> ConfigError {
    return ConfigError(where, path, "malformed key path: " + why +
                                        " (expected e.g. fusion.strategy, measurements[1].sigma or measurements[gps].sigma)");
  };
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) throw bad("unterminated or empty [index]");
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (!std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); })) {
        const bool signed_number = digits.size() > 1 && (digits[0] == '-' || digits[0] == '+') &&
                                   std::isdigit(static_cast<unsigned char>(digits[1]));
        if (signed_number || !std::all_of(digits.begin(), digits.end(), label_char))
          throw bad("index '" + excerpt(digits) + "' is not a non-negative integer (nor a label of letters, digits, '_', '-')");
        out.push_back({true, digits, 0, true});
        i = close + 1;
        if (i < path.size() && path[i] == '.') {
          ++i;
          if (i == path.size()) throw bad("trailing '.'");
        }
        continue;
      }
      // No std::stoul: an index past any real list is an error, not an exception escaping.
      if (digits.size() > 9) throw bad("index '" + excerpt(digits) + "' is too large (at most 999999999)");
      out.push_back({true, "", static_cast<std::size_t>(std::strtoul(digits.c_str(), nullptr, 10))});
      i = close + 1;
      if (i < path.size() && path[i] == '.') {
        ++i;
        if (i == path.size()) throw bad("trailing '.'");
      }
      continue;
    }
    const std::size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (key.empty()) throw bad("empty key");
    out.push_back({false, key, 0});
    i = end == std::string::npos ? path.size() : end;
    if (i < path.size() && path[i] == '.') {
      ++i;
      if (i == path.size()) throw bad("trailing '.'");
    }
  }
  if (out.empty()) throw bad("empty path");
  return out;
}

// A copy of `node` without source marks, so that locations never point into the --set text.
// The copy expands aliases, so it is bounded: a --set value that is an alias bomb is refused
// once the copy passes `budget` nodes instead of exhausting memory.
YAML::Node without_marks(const YAML::Node& node, std::size_t& budget, const std::string& path) {
  if (budget-- == 0)
    throw ConfigError("--set", path, "the value expands to more than 1000000 nodes (YAML aliases repeating anchors?)");
  switch (node.Type()) {
    case YAML::NodeType::Scalar: {
      YAML::Node out(node.Scalar());
      out.SetTag(node.Tag());  // keeps "!" of a quoted scalar: "1e3" stays a string
      return out;
    }
    case YAML::NodeType::Sequence: {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const YAML::Node& e : node) out.push_back(without_marks(e, budget, path));
      return out;
    }
    case YAML::NodeType::Map: {
      YAML::Node out(YAML::NodeType::Map);
      for (auto it = node.begin(); it != node.end(); ++it)
        out[it->first.Scalar()] = without_marks(it->second, budget, path);
      return out;
    }
    default: return YAML::Node(YAML::NodeType::Null);
  }
}

// Host sections that a dotted --set path may create when the file lacks them
// (--set monte_carlo.runs=40 on a covariance scenario without `monte_carlo:`).
bool is_host_section(const std::string& path) {
  static const std::set<std::string> sections = {
      "trajectory", "trajectory.columns", "trajectory.smoothing", "propagation", "fusion",
      "fusion.feedback", "fusion.options", "monte_carlo", "output"};
  return sections.count(path) > 0;
}

std::vector<std::string> map_keys(const YAML::Node& node) {
  std::vector<std::string> keys;
  for (auto it = node.begin(); it != node.end(); ++it) keys.push_back(it->first.Scalar());
  return keys;
}

}  // namespace

std::string excerpt(const std::string& text, std::size_t max_chars) {
  if (text.size() <= max_chars) return text;
  std::size_t cut = max_chars;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // UTF-8 boundary
  return text.substr(0, cut) + "... (" + std::to_string(text.size()) + " characters)";
}

std::string mark_text(const std::string& file, const YAML::Mark& mark) {
  if (mark.is_null()) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}


namespace {

// The label an entry of a plugin list answers to: its `label`, else its `plugin`.
std::string entry_label(const YAML::Node& entry) {
  if (!entry.IsMap()) return "";
  for (const char* key : {"label", "plugin"})
    if (entry[key] && entry[key].IsScalar()) return entry[key].Scalar();
  return "";
}

// Walks every segment but the last from `root` (creating missing host sections when `create`),
// turning [label] segments into indices. Returns the parent of the last segment; `canonical` is
// the path with indices only, as error messages name keys.
YAML::Node walk_to_parent(const YAML::Node& root, std::vector<Segment>& segments, const std::string& path,
                          const std::string& file, bool create, std::string& canonical) {
  YAML::Node node = root;
  canonical.clear();
  for (std::size_t s = 0; s < segments.size(); ++s) {
    Segment& seg = segments[s];
    const bool last = s + 1 == segments.size();
    const std::string here = canonical.empty() ? "the top level of " + file : "'" + canonical + "'";
    if (seg.is_index) {
      const std::string shown = "[" + (seg.is_label ? seg.key : std::to_string(seg.index)) + "]";
      if (!node.IsSequence()) throw ConfigError("--set", path, shown + ": " + here + " is not a list");
      if (seg.is_label) {
        std::vector<std::string> labels;
        for (std::size_t i = 0; i < node.size(); ++i) labels.push_back(entry_label(node[i]));
        const auto found = std::find(labels.begin(), labels.end(), seg.key);
        if (found == labels.end()) {
          std::string message = "no entry labelled '" + seg.key + "' in " + here;
          std::string listed;
          for (const std::string& l : labels)
            if (!l.empty()) listed += (listed.empty() ? "" : ", ") + l;
          const std::string guess = closest_word(seg.key, labels);
          if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
          if (!listed.empty()) message += "; its labels: " + listed;
          throw ConfigError("--set", path, message);
        }
        seg.index = static_cast<std::size_t>(found - labels.begin());
      }
      if (seg.index >= node.size())
        throw ConfigError("--set", path, "no element [" + std::to_string(seg.index) + "] in " + here +
                                             " (it has " + std::to_string(node.size()) + ")");
      canonical += "[" + std::to_string(seg.index) + "]";
      if (last) return node;
      node.reset(node[seg.index]);  // rebinds (operator= would overwrite the tree)
      continue;
    }
    if (!node.IsMap()) throw ConfigError("--set", path, "'" + seg.key + "': " + here + " is not a map");
    const std::string parent_path = canonical;
    canonical += (canonical.empty() ? "" : ".") + seg.key;
    if (last) return node;
    const YAML::Node& const_node = node;
    const bool exists = const_node[seg.key].IsDefined();
    const bool is_null = exists && const_node[seg.key].IsNull();
    if (create && (!exists || is_null) && is_host_section(canonical)) {
      node[seg.key] = YAML::Node(YAML::NodeType::Map);  // a section the schema knows
    } else if (!exists || (!create && is_null)) {
      std::string message = "no key '" + seg.key + "' in " + (parent_path.empty() ? "the top level of " + file : "'" + parent_path + "'");
      std::vector<std::string> candidates = map_keys(node);
      if (s == 0)
        for (const char* section : {"trajectory", "propagation", "fusion", "monte_carlo", "output"})
          candidates.push_back(section);
      const std::string guess = closest_word(seg.key, candidates);
      if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
      throw ConfigError("--set", path, message);
    }
    node.reset(node[seg.key]);
  }
  return node;
}

}  // namespace

std::string apply_override(YAML::Node& root, const std::string& override_text, const std::string& file) {
  const std::size_t eq = override_text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set", override_text, "expected key.path=value");
  const std::string path = override_text.substr(0, eq);
  const std::string value_text = override_text.substr(eq + 1);
  std::vector<Segment> segments = parse_path(path, "--set");

  YAML::Node value;
  try {
    std::size_t budget = 1'000'000;
    value = without_marks(YAML::Load(value_text), budget, path);
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set", path, "cannot parse the value as YAML: " + excerpt(e.msg));
  }
  std::string canonical;
  YAML::Node parent = walk_to_parent(root, segments, path, file, true, canonical);
  const Segment& last = segments.back();
  if (last.is_index)
    parent[last.index] = value;
  else
    parent[last.key] = value;  // replaces, or adds a new key under an existing map
  return canonical;
}

std::string canonical_path(const YAML::Node& root, const std::string& path, const std::string& file) {
  std::vector<Segment> segments = parse_path(path, "--set");
  std::string canonical;
  walk_to_parent(root, segments, path, file, false, canonical);
  return canonical;
}

YAML::Node value_at(const YAML::Node& root, const std::string& path, const std::string& file) {
  std::vector<Segment> segments = parse_path(path, "--set");
  std::string canonical;
  const YAML::Node parent = walk_to_parent(root, segments, path, file, false, canonical);
  const Segment& last = segments.back();
  const YAML::Node value = last.is_index ? parent[last.index] : parent[last.key];
  if (!value.IsDefined())
    throw ConfigError("--set", path, "no key '" + last.key + "' in " +
                                         (canonical.size() > last.key.size() ? "'" + canonical.substr(0, canonical.size() - last.key.size() - 1) + "'" : "the top level of " + file));
  return value;
}

void reject_duplicate_keys(const YAML::Node& node, const std::string& file, const std::string& path) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      const std::string child = path.empty() ? key : path + "." + key;
      if (!seen.insert(key).second)
        throw ConfigError(mark_text(file, it->first.Mark()), child, "duplicate key");
      reject_duplicate_keys(it->second, file, child);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      reject_duplicate_keys(node[i], file, path + "[" + std::to_string(i) + "]");
  }
}

}  // namespace pntfuse::runtime::detail
