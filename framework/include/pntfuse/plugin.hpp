#pragma once
// Common base of every plugin and what the host tells it (PluginContext). The library's entry
// points, the ABI handshake and the PNTFUSE_REGISTER_* macros are in registration.hpp.
//
// A plugin library (.so) exports exactly three C symbols, defined by PNTFUSE_REGISTER_*:
//   const PluginHandshake* pntfuse_plugin_handshake();                   // read before anything else
//   Plugin* pntfuse_plugin_create(char* error, std::size_t error_size);  // never throws
//   void pntfuse_plugin_destroy(Plugin* plugin);                         // deletes with the library's code
// Every instance the host gets from the library (created or cloned) is deleted by the latter.
#include <pntfuse/config.hpp>
#include <pntfuse/export.hpp>
#include <pntfuse/logging.hpp>
#include <pntfuse/types.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace pntfuse {

enum class PluginKind : std::uint32_t { state_block = 1, measurement_processor = 2, fusion_strategy = 3 };

PNTFUSE_SDK_API const char* to_string(PluginKind kind);

// What the host tells a plugin about the scenario before configure(): its own label, the
// host's logger, and the state blocks configured so far (all of them, for processors and
// strategies), so a processor can default to "the inertial block" without naming it.
struct BlockInfo {
  std::string label;
  std::string plugin;
  std::vector<std::string> state_names;
  bool inertial = false;  // the block models strapdown INS errors (StateBlock::inertial() != nullptr)
};

struct PluginContext {
  std::string label;
  const Logger* logger = nullptr;
  std::vector<BlockInfo> blocks;
};

class PNTFUSE_SDK_API Plugin {
 public:
  virtual ~Plugin();
  Plugin() = default;
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;

  // Second construction phase: read and validate this plugin's scenario node. Throw ConfigError
  // (via ConfigNode accessors or ConfigNode::fail) for anything wrong.
  virtual void configure(const ConfigNode& config) = 0;

  // Called by the host before configure().
  void attach(PluginContext context);
  const std::string& label() const { return context_.label; }
  const Logger& logger() const { return context_.logger ? *context_.logger : null_logger(); }
  const PluginContext& context() const { return context_; }

 private:
  PluginContext context_;
};

}  // namespace pntfuse
