#include "imu_presets.hpp"

#include <cmath>

namespace pntfuse::inertial {
namespace {

constexpr double kDeg_rad = M_PI / 180.0;
constexpr double kDegPerHour_rad_s = kDeg_rad / 3600.0;
constexpr double kDegPerSqrtHour_rad_sqrt_s = kDeg_rad / 60.0;  // √3600 s = 60 √s
constexpr double kStandardGravity_m_s2 = 9.80665;                // 1 g for µg / mg figures
constexpr double kFoot_m = 0.3048;
constexpr double kBiasCorrelationTime_s = 3600.0;  // assumed for both (docs/models/pinson15.md)

ImuErrorModel make(double vrw_m_s_sqrt_s, double arw_rad_sqrt_s, double accel_bias_m_s2,
                   double gyro_bias_rad_s) {
  ImuErrorModel m;
  m.accel_random_walk_sigma.setConstant(vrw_m_s_sqrt_s);
  m.gyro_random_walk_sigma.setConstant(arw_rad_sqrt_s);
  m.accel_bias_sigma.setConstant(accel_bias_m_s2);
  m.accel_bias_tau_s.setConstant(kBiasCorrelationTime_s);
  m.gyro_bias_sigma.setConstant(gyro_bias_rad_s);
  m.gyro_bias_tau_s.setConstant(kBiasCorrelationTime_s);
  return m;
}

// Honeywell HG9900 IMU brochure (N61-1638-000-000): gyro bias 0.003 °/h, ARW 0.002 °/√h,
// accelerometer bias 25 µg. The brochure gives no velocity random walk (NavToolkit's
// hg9900_model notes the same); we use the navigation-grade accelerometer noise of Groves 2nd ed.
// §4.4.3, 20 µg/√Hz (= 1.96e-4 m/s/√s ≈ 0.012 m/s/√h), so that VRW is not silently zero.
ImuErrorModel hg9900() {
  return make(20e-6 * kStandardGravity_m_s2, 0.002 * kDegPerSqrtHour_rad_sqrt_s,
              25e-6 * kStandardGravity_m_s2, 0.003 * kDegPerHour_rad_s);
}

// Honeywell HG1700 (AG58/AG62) IMU data sheet: gyro bias 1 °/h, ARW 0.125 °/√h,
// accelerometer bias 1 mg, VRW 0.065 ft/s/√h.
ImuErrorModel hg1700() {
  return make(0.065 * kFoot_m / 60.0, 0.125 * kDegPerSqrtHour_rad_sqrt_s,
              1e-3 * kStandardGravity_m_s2, 1.0 * kDegPerHour_rad_s);
}

}  // namespace

std::optional<ImuErrorModel> imu_preset(const std::string& name) {
  if (name == "hg9900") return hg9900();
  if (name == "hg1700") return hg1700();
  return std::nullopt;
}

std::vector<std::string> imu_preset_names() { return {"hg9900", "hg1700"}; }

}  // namespace pntfuse::inertial
