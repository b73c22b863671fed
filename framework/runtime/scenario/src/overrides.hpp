#pragma once
// Internal to the scenario area: YAML-tree helpers shared by loading and resolution.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace pntfuse::runtime::detail {

// Applies one "--set key.path=value" to the document (value parsed as YAML). Throws ConfigError
// ("--set: key.path: ...") for a malformed override or a path that does not exist; a missing
// last key under an existing map is added. List entries are addressed by index or by label
// (measurements[gps]). Returns the path with labels turned into indices.
std::string apply_override(YAML::Node& root, const std::string& override_text, const std::string& file);

// `path` with its [label] segments turned into indices (ConfigError like apply_override when
// an entry does not exist).
std::string canonical_path(const YAML::Node& root, const std::string& path, const std::string& file);

// The node at `path` (addressed as by apply_override); ConfigError like it when it does not exist.
YAML::Node value_at(const YAML::Node& root, const std::string& path, const std::string& file);

// Throws ConfigError at the second occurrence of a key repeated within one map.
void reject_duplicate_keys(const YAML::Node& node, const std::string& file,
                           const std::string& path = "");

// `text` itself when at most `max_chars` long, else its first `max_chars` bytes (cut at a UTF-8
// boundary) and "... (N characters)": what an error message echoes of a bad value.
std::string excerpt(const std::string& text, std::size_t max_chars = 200);

std::string mark_text(const std::string& file, const YAML::Mark& mark);

// Parses the text of a scenario: exactly one YAML document whose top level is a map, at most
// 1e6 nodes after alias expansion, no duplicate keys. Throws ConfigError (file:line:col).
YAML::Node parse_scenario_document(const std::string& text, const std::string& file);

}  // namespace pntfuse::runtime::detail
