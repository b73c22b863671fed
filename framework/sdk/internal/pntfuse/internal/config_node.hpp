#pragma once
// Internal to pntfuse (SDK library and host; never installed, not visible to plugins): the
// yaml-cpp node behind a ConfigNode and the host's bookkeeping of the keys read. Reached through
// the `pntfuse_sdk_internal` CMake target.
#include <pntfuse/config.hpp>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <memory>
#include <set>
#include <string>

namespace pntfuse {

struct ConfigNode::Impl {
  YAML::Node node;
  std::string file;                          // as given, for messages
  std::filesystem::path base_dir;            // for relative paths
  std::string key_path;                      // dotted path of `node` from the document root
  std::shared_ptr<std::set<std::string>> used;  // dotted paths read so far (shared by the document)
};

// The host's access to ConfigNode (a friend of it).
struct PNTFUSE_SDK_API ConfigNodeAccess {
  // Wraps an existing yaml-cpp node (the scenario document after --set overrides); `used` is
  // shared with the rest of the document (null: a new document).
  static ConfigNode make(YAML::Node node, std::string file, std::filesystem::path base_dir,
                         std::string key_path, std::shared_ptr<std::set<std::string>> used);
  static const ConfigNode::Impl& impl(const ConfigNode& node) { return *node.impl_; }
  // Marks `key` of `node` as read (every accessor does; the host also for an explicitly empty
  // section).
  static void mark_used(const ConfigNode& node, const std::string& key);
};

// parse_config() of a file's text; ConfigError "cannot open file" when it cannot be read.
PNTFUSE_SDK_API ConfigNode load_config_file(const std::filesystem::path& file);

}  // namespace pntfuse
