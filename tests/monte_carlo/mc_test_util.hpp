#pragma once
// Shared helpers of the Monte Carlo tests: the shipped scenarios resolved with --set overrides.
#include <pntfuse/runtime/monte_carlo_mode.hpp>
#include <pntfuse/runtime/plugin_loader.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace pntfuse::test {

// The build tree's copy of configs/NAME, beside the generated data (data/generated/).
inline std::filesystem::path config_file(const std::string& name) {
  return std::filesystem::path(PNTFUSE_CONFIG_DIR) / name;
}

// A resolved scenario plus the loader that keeps its plugin libraries loaded.
struct LoadedScenario {
  std::unique_ptr<runtime::PluginLoader> loader;
  runtime::ResolvedScenario resolved;
  runtime::Trajectory truth() const {
    const runtime::Scenario& s = resolved.scenario;
    return runtime::Trajectory::load_csv(s.trajectory.file, s.trajectory.columns, s.trajectory.smoothing);
  }
};

inline LoadedScenario load(const std::string& config, std::vector<std::string> overrides) {
  overrides.push_back("output.plots=false");
  LoadedScenario out;
  out.loader = std::make_unique<runtime::PluginLoader>(null_logger());
  out.resolved = runtime::resolve_scenario(runtime::load_scenario(config_file(config), overrides),
                                           *out.loader, null_logger());
  return out;
}

inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("pntfuse_mc_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline double sampling_sigma_of_std(long runs) { return 1.0 / std::sqrt(2.0 * (runs - 1.0)); }

}  // namespace pntfuse::test
