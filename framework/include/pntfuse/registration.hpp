#pragma once
// Registration of a plugin class, in the one source file of the plugin library that does it:
// PNTFUSE_REGISTER_<KIND>(Class, "name", "version", "summary") defines the library's three C
// entry points (plugin.hpp) and its ABI handshake. The name and kind given here are the only
// declaration of them: pntfuse_add_plugin reads the name (the file is <name>.so), the host the
// rest from the handshake.
//
// The host checks the handshake (API version first, then kind, compiler/standard-library ABI,
// Eigen version and alignment, the size and alignment of every type crossing the boundary) and
// refuses a mismatch naming the plugin and the field.
#include <pntfuse/config.hpp>
#include <pntfuse/export.hpp>
#include <pntfuse/fusion_strategy.hpp>
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/plugin.hpp>
#include <pntfuse/state_block.hpp>
#include <pntfuse/types.hpp>
#include <pntfuse/version.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>

// Layout of the types crossing the boundary, X(handshake field, sizeof | alignof, type): the
// plugin's values against the host's. Fixed order: append only, with an API version bump.
#define PNTFUSE_DETAIL_LAYOUT(X)                                       \
  X(sizeof_nav_solution, sizeof, NavSolution)                          \
  X(alignof_nav_solution, alignof, NavSolution)                        \
  X(sizeof_measurement_model, sizeof, MeasurementModel)                \
  X(sizeof_discrete_dynamics, sizeof, DiscreteDynamics)                \
  X(sizeof_plugin_context, sizeof, PluginContext)                      \
  /* API version 2 */                                                  \
  X(sizeof_measurement, sizeof, Measurement)                           \
  X(sizeof_continuous_model, sizeof, ContinuousModel)                  \
  X(sizeof_noise_term, sizeof, NoiseTerm)                              \
  X(sizeof_update_result, sizeof, UpdateResult)                        \
  X(sizeof_imu_error_model, sizeof, ImuErrorModel)                     \
  X(alignof_imu_error_model, alignof, ImuErrorModel)                   \
  X(sizeof_inertial_state, sizeof, InertialState)                      \
  X(alignof_inertial_state, alignof, InertialState)                    \
  X(sizeof_block_info, sizeof, BlockInfo)                              \
  X(sizeof_config_node, sizeof, ConfigNode)                            \
  X(sizeof_config_error, sizeof, ConfigError)                          \
  X(sizeof_rng, sizeof, Rng)                                           \
  X(sizeof_plugin, sizeof, Plugin)                                     \
  X(sizeof_state_block, sizeof, StateBlock)                            \
  X(sizeof_measurement_processor, sizeof, MeasurementProcessor)        \
  X(sizeof_fusion_strategy, sizeof, FusionStrategy)

namespace pntfuse {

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
#define PNTFUSE_DETAIL_LAYOUT_FIELD(field, op, type) std::uint32_t field;
  PNTFUSE_DETAIL_LAYOUT(PNTFUSE_DETAIL_LAYOUT_FIELD)
#undef PNTFUSE_DETAIL_LAYOUT_FIELD
};

}  // namespace pntfuse

#define PNTFUSE_DETAIL_STR2(x) #x
#define PNTFUSE_DETAIL_STR(x) PNTFUSE_DETAIL_STR2(x)
// Compiler and C++ standard-library ABI of the translation unit that expands it.
#define PNTFUSE_ABI_ID                                                        \
  "gcc-" PNTFUSE_DETAIL_STR(__GNUC__) "/libstdc++-" PNTFUSE_DETAIL_STR(       \
      _GLIBCXX_RELEASE) "/cxx11abi-" PNTFUSE_DETAIL_STR(_GLIBCXX_USE_CXX11_ABI)

#define PNTFUSE_DETAIL_LAYOUT_VALUE(field, op, type) static_cast<std::uint32_t>(op(::pntfuse::type)),

// Expanded inside the plugin, so every field describes the plugin's own build.
#define PNTFUSE_DETAIL_HANDSHAKE(kind_, name_, version_, summary_)                          \
  ::pntfuse::PluginHandshake {                                                              \
    ::pntfuse::kPluginApiVersion, kind_, name_, version_, summary_, PNTFUSE_ABI_ID,         \
        static_cast<std::uint32_t>(EIGEN_WORLD_VERSION * 10000 + EIGEN_MAJOR_VERSION * 100 + \
                                   EIGEN_MINOR_VERSION),                                    \
        static_cast<std::uint32_t>(EIGEN_MAX_ALIGN_BYTES),                                  \
        PNTFUSE_DETAIL_LAYOUT(PNTFUSE_DETAIL_LAYOUT_VALUE)                                  \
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
