#pragma once
// Common base of every plugin, the ABI handshake, and the registration macros.
//
// A plugin library (.so) exports exactly three C symbols, defined by PNTFUSE_REGISTER_*:
//   const PluginHandshake* pntfuse_plugin_handshake();                   // read before anything else
//   Plugin* pntfuse_plugin_create(char* error, std::size_t error_size);  // never throws
//   void pntfuse_plugin_destroy(Plugin* plugin);                         // deletes with the library's code
// Every instance the host gets from the library (created or cloned) is deleted by the latter.
// The host checks the handshake (API version first, then kind, compiler/standard-library ABI,
// Eigen version and alignment, sizes of the boundary types) and refuses mismatches by name.
#include <pntfuse/config.hpp>
#include <pntfuse/export.hpp>
#include <pntfuse/logging.hpp>
#include <pntfuse/types.hpp>
#include <pntfuse/version.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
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

// Fixed layout: never reorder; append only, with an API version bump.
struct PluginHandshake {
  std::uint32_t api_version;
  PluginKind kind;
  const char* name;
  const char* version;
  const char* summary;
  const char* abi_id;
  std::uint32_t eigen_version;  // world*10000 + major*100 + minor
  std::uint32_t eigen_max_align_bytes;
  std::uint32_t sizeof_nav_solution;
  std::uint32_t alignof_nav_solution;
  std::uint32_t sizeof_measurement_model;
  std::uint32_t sizeof_discrete_dynamics;
  std::uint32_t sizeof_plugin_context;
};

#define PNTFUSE_DETAIL_STR2(x) #x
#define PNTFUSE_DETAIL_STR(x) PNTFUSE_DETAIL_STR2(x)
// Compiler and C++ standard-library ABI of the translation unit that expands it.
#define PNTFUSE_ABI_ID                                                        \
  "gcc-" PNTFUSE_DETAIL_STR(__GNUC__) "/libstdc++-" PNTFUSE_DETAIL_STR(       \
      _GLIBCXX_RELEASE) "/cxx11abi-" PNTFUSE_DETAIL_STR(_GLIBCXX_USE_CXX11_ABI)

// Expanded inside the plugin, so every field describes the plugin's own build.
#define PNTFUSE_DETAIL_HANDSHAKE(kind_, name_, version_, summary_)                          \
  ::pntfuse::PluginHandshake {                                                              \
    ::pntfuse::kPluginApiVersion, kind_, name_, version_, summary_, PNTFUSE_ABI_ID,         \
        static_cast<std::uint32_t>(EIGEN_WORLD_VERSION * 10000 + EIGEN_MAJOR_VERSION * 100 + \
                                   EIGEN_MINOR_VERSION),                                    \
        static_cast<std::uint32_t>(EIGEN_MAX_ALIGN_BYTES),                                  \
        static_cast<std::uint32_t>(sizeof(::pntfuse::NavSolution)),                         \
        static_cast<std::uint32_t>(alignof(::pntfuse::NavSolution)),                        \
        static_cast<std::uint32_t>(sizeof(::pntfuse::MeasurementModel)),                    \
        static_cast<std::uint32_t>(sizeof(::pntfuse::DiscreteDynamics)),                    \
        static_cast<std::uint32_t>(sizeof(::pntfuse::PluginContext))                        \
  }

#define PNTFUSE_DETAIL_REGISTER(Class, Base, kind_, name_, version_, summary_)                  \
  PNTFUSE_PLUGIN_EXPORT const ::pntfuse::PluginHandshake* pntfuse_plugin_handshake() {          \
    static const ::pntfuse::PluginHandshake handshake =                                         \
        PNTFUSE_DETAIL_HANDSHAKE(kind_, name_, version_, summary_);                             \
    return &handshake;                                                                          \
  }                                                                                             \
  PNTFUSE_PLUGIN_EXPORT ::pntfuse::Plugin* pntfuse_plugin_create(char* error,                   \
                                                                 std::size_t error_size) {      \
    try {                                                                                       \
      return static_cast<::pntfuse::Plugin*>(static_cast<Base*>(new Class()));                  \
    } catch (const std::exception& e) {                                                         \
      if (error && error_size) std::strncpy(error, e.what(), error_size - 1);                   \
    } catch (...) {                                                                             \
      if (error && error_size) std::strncpy(error, "unknown exception", error_size - 1);        \
    }                                                                                           \
    return nullptr;                                                                             \
  }                                                                                             \
  PNTFUSE_PLUGIN_EXPORT void pntfuse_plugin_destroy(::pntfuse::Plugin* plugin) noexcept {       \
    delete plugin;                                                                              \
  }

// Use exactly one of these, once, in one source file of the plugin library.
#define PNTFUSE_REGISTER_STATE_BLOCK(Class, name, version, summary)                          \
  PNTFUSE_DETAIL_REGISTER(Class, ::pntfuse::StateBlock, ::pntfuse::PluginKind::state_block, \
                          name, version, summary)
#define PNTFUSE_REGISTER_MEASUREMENT_PROCESSOR(Class, name, version, summary)      \
  PNTFUSE_DETAIL_REGISTER(Class, ::pntfuse::MeasurementProcessor,                  \
                          ::pntfuse::PluginKind::measurement_processor, name, version, \
                          summary)
#define PNTFUSE_REGISTER_FUSION_STRATEGY(Class, name, version, summary)                    \
  PNTFUSE_DETAIL_REGISTER(Class, ::pntfuse::FusionStrategy,                                \
                          ::pntfuse::PluginKind::fusion_strategy, name, version, summary)

}  // namespace pntfuse
