// trajgen: motion profile (YAML) → truth CSV (docs/scenario.md "Truth CSV").
// See docs/data.md "Trajectories".
#include <pntfuse/internal/config_node.hpp>
#include <pntfuse/runtime/motion_profile.hpp>

#include <charconv>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace {

constexpr const char* kUsage =
    "usage: trajgen PROFILE.yaml -o OUTPUT.csv [--rate HZ]\n"
    "  Integrates the motion profile on the WGS-84 ellipsoid and writes a truth CSV\n"
    "  (t, lat_deg, lon_deg, alt_m, vn, ve, vd, roll_deg, pitch_deg, yaw_deg).\n"
    "  --rate HZ   output rate, overriding the profile's rate_hz\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "error: %s\n%s", message.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string profile_file, output_file;
  double rate_hz = 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (arg == "-o" || arg == "--rate") {
      if (i + 1 >= argc) return usage_error(arg + " needs a value");
      const std::string value = argv[++i];
      if (arg == "-o") {
        output_file = value;
      } else {
        const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), rate_hz);
        if (ec != std::errc() || end != value.data() + value.size() || !(rate_hz > 0.0))
          return usage_error("--rate expects a positive number of Hz, got '" + value + "'");
      }
    } else if (!arg.empty() && arg[0] == '-') {
      return usage_error("unknown option '" + arg + "'");
    } else if (profile_file.empty()) {
      profile_file = arg;
    } else {
      return usage_error("unexpected argument '" + arg + "'");
    }
  }
  if (profile_file.empty() || output_file.empty()) return usage_error("a profile and -o OUTPUT are required");
  try {
    pntfuse::runtime::MotionProfile profile =
        pntfuse::runtime::parse_motion_profile(pntfuse::load_config_file(profile_file));
    if (rate_hz > 0.0) profile.rate_hz = rate_hz;
    const auto samples = pntfuse::runtime::generate_trajectory(profile);
    pntfuse::runtime::write_truth_csv(output_file, samples);
    std::printf("wrote %s: %zu samples, %.1f s at %g Hz\n", output_file.c_str(), samples.size(),
                profile.duration_s(), profile.rate_hz);
  } catch (const pntfuse::ConfigError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
