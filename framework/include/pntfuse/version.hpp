#pragma once
#include <cstdint>

namespace pntfuse {

// Bumped whenever any type or virtual function that crosses the plugin boundary changes.
// The host refuses plugins built against another API version.
inline constexpr std::uint32_t kPluginApiVersion = 3;

// Release version of pntfuse itself (host, SDK library, built-in plugins).
inline constexpr const char* kVersionString = "0.1.0";

}  // namespace pntfuse
