#pragma once
// Motion profiles → kinematically consistent truth trajectories (the engine of apps/trajgen).
//
// The vehicle flies with speed V along the flight path, heading ψ and flight-path angle γ:
//   v_ned = V [cos γ cos ψ, cos γ sin ψ, −sin γ],
// each segment driving one of ψ̇, γ or V̇ through a smooth trapezoid: a quintic ramp
// r(s) = 10s³ − 15s⁴ + 6s⁵ (C², zero slope and curvature at both ends) up over `ramp` seconds,
// a hold, and the mirrored ramp down. ψ, γ and V follow in closed form, so v_ned is C² and the
// specific force is continuous with bounded jerk. Position integrates v_ned on the WGS-84
// ellipsoid (L̇ = v_N/(R_N+h), λ̇ = v_E/((R_E+h) cos L), ḣ = −v_D) by RK4 with steps ≤ 0.01 s.
// Attitude: yaw = ψ, pitch = γ, roll = atan(V cos γ · ψ̇ / g(L, h)) (coordinated turn, no
// wind, zero angle of attack and sideslip).
#include <pntfuse/config.hpp>
#include <pntfuse/runtime/trajectory.hpp>

#include <filesystem>
#include <vector>

namespace pntfuse::runtime {

struct Maneuver {
  enum class Kind { straight, turn, climb, accelerate };
  Kind kind = Kind::straight;
  double duration_s = 0.0;  // ramps included
  double ramp_s = 0.0;      // each of the two ramps; 0 for straight
  // Hold value: turn rate ψ̇ (rad/s, + = clockwise seen from above), flight-path angle γ
  // (rad, + = climbing) or acceleration V̇ (m/s²).
  double peak = 0.0;
};

struct MotionProfile {
  double lat_rad = 0.0, lon_rad = 0.0, alt_m = 0.0;  // start position (WGS-84)
  double heading_rad = 0.0;
  double speed_m_s = 0.0;
  double rate_hz = 10.0;  // output sample rate
  std::vector<Maneuver> maneuvers;
  double duration_s() const;
};

// Kinematics (no position) at time t since the start of the profile.
struct MotionState {
  double heading_rad, heading_rate_rad_s, flight_path_rad, speed_m_s;
};

// Parses a motion profile YAML (see docs/data.md "Trajectories"); unknown keys, missing keys
// and segments too short for their ramps are ConfigErrors with file:line:col and key.
MotionProfile parse_motion_profile(const ConfigNode& root);

MotionState motion_state(const MotionProfile& profile, double t_s);

// Samples at k / rate_hz for k = 0 .. floor(duration · rate_hz).
std::vector<TrajectorySample> generate_trajectory(const MotionProfile& profile);

// Writes a truth CSV (docs/scenario.md "Truth CSV"; lat/lon to 1e-12°, alt 1e-6 m, velocity
// 1e-8 m/s, angles 1e-9°), atomically (temporary file renamed onto `file`).
void write_truth_csv(const std::filesystem::path& file, const std::vector<TrajectorySample>& samples);

}  // namespace pntfuse::runtime
