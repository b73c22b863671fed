#pragma once
// Host side of the plugin boundary: finds <name>.so in the plugin search path, loads it with
// Boost.DLL (RTLD_NOW | RTLD_LOCAL), checks its handshake and creates configured instances that
// keep their library loaded. All loading happens on the main thread.
#include <pntfuse/config.hpp>
#include <pntfuse/fusion_strategy.hpp>
#include <pntfuse/logging.hpp>
#include <pntfuse/plugin.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace pntfuse::runtime {

// A plugin that cannot be found, loaded, checked, created or configured (bad input: exit 2).
// The message names the plugin and its file.
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LoadedPluginInfo {
  std::string name;
  std::string version;
  std::string summary;
  PluginKind kind = PluginKind::state_block;
  std::filesystem::path file;
};

class PluginLibrary;  // one loaded .so; shared by every instance created from it

struct DiscoveredPlugin {
  std::filesystem::path file;
  std::string name;                        // file stem
  std::shared_ptr<const PluginLibrary> library;  // null when broken
  std::string error;                       // why it is broken
  bool shadowed = false;                   // a plugin of the same name comes earlier in the path
};

class PluginLoader {
 public:
  // Search path: `front_dirs`, then $PNTFUSE_PLUGIN_PATH (colon-separated), then
  // default_plugin_dir(). Relative directories are taken from the working directory and stored
  // absolute, so every reported file is absolute.
  explicit PluginLoader(const Logger& logger, std::vector<std::filesystem::path> front_dirs = {});
  ~PluginLoader();
  PluginLoader(const PluginLoader&) = delete;
  PluginLoader& operator=(const PluginLoader&) = delete;

  // Puts `dirs` (e.g. the scenario's plugin_paths) at the front of the search path.
  void prepend_dirs(const std::vector<std::filesystem::path>& dirs);
  const std::vector<std::filesystem::path>& search_dirs() const { return dirs_; }
  // The plugins installed with the SDK library this process runs with: <dir of
  // libpntfuse_sdk.so>/pntfuse/plugins, i.e. <prefix>/lib/pntfuse/plugins (beside the host's
  // ../lib), in the build tree as in the install tree.
  static std::filesystem::path default_plugin_dir();

  // Finds and loads <name>.so and checks that it is a plugin of `kind`. Throws PluginError.
  std::shared_ptr<const PluginLibrary> open(const std::string& name, PluginKind kind);
  // Loads one file and checks its handshake (any kind). Throws PluginError.
  std::shared_ptr<const PluginLibrary> open_file(const std::filesystem::path& file);

  // Every *.so in the search path, in search order, loaded and checked.
  std::vector<DiscoveredPlugin> discover();

 private:
  const Logger& logger_;
  std::vector<std::filesystem::path> dirs_;
  std::map<std::string, std::shared_ptr<const PluginLibrary>> cache_;  // by canonical path
};

class PluginLibrary {
 public:
  const LoadedPluginInfo& info() const { return info_; }

  // New instance: factory, attach(context), configure(config). A factory failure becomes a
  // PluginError; an exception in configure a ConfigError (its own file:line:col and key when it
  // is one, else the plugin node's), both naming label, plugin and file.
  // T must match info().kind. Thread-safe only if the plugin's constructor and configure are.
  template <class T>
  std::shared_ptr<T> create(PluginContext context, const ConfigNode& config) const;

  // FusionStrategy::clone() of `prototype`, an instance created by this library: a configured
  // copy with no states that, like `create`'s instances, keeps the library loaded. Thread-safe.
  std::shared_ptr<FusionStrategy> clone(const FusionStrategy& prototype) const;

  struct Impl;
  explicit PluginLibrary(std::unique_ptr<Impl> impl, LoadedPluginInfo info);
  ~PluginLibrary();

 private:
  std::shared_ptr<Plugin> create_plugin(PluginContext context, const ConfigNode& config) const;
  // Owns an instance of this library's: the deleter calls the library's pntfuse_plugin_destroy
  // and keeps the library loaded until it has run.
  std::shared_ptr<Plugin> own(Plugin* plugin) const;
  std::shared_ptr<Impl> impl_;
  LoadedPluginInfo info_;
};

template <class T>
std::shared_ptr<T> PluginLibrary::create(PluginContext context, const ConfigNode& config) const {
  std::shared_ptr<Plugin> plugin = create_plugin(std::move(context), config);
  std::shared_ptr<T> typed = std::dynamic_pointer_cast<T>(plugin);
  if (!typed)
    throw PluginError("plugin '" + info_.name + "' (" + info_.file.string() +
                      ") did not create a " + to_string(info_.kind));
  return typed;
}

}  // namespace pntfuse::runtime
