#pragma once
// Doppler LiDAR: velocity wrt Earth of the sensor point, resolved in sensor axes,
//   z = C_b^s [ C_n^b v^n + ω_eb^b × l_b ] + noise,   ω_eb^b = ω_ib^b − C_n^b ω_ie^n
// (rigid-body kinematics of the sensor point at lever arm l_b; the same lever-arm velocity
// term as for a GNSS antenna in Groves 2nd ed. ch. 14). C_s^b is the sensor-to-body mounting rotation from
// `sensor_rotation_rpy_deg` (C_s^b = Rz(yaw) Ry(pitch) Rx(roll)).
// About the reference with error estimate x (see pntfuse/sensor_helpers.hpp), C_n^b = Ĉ_n^b exp(−[ψ×]),
// v = v̂ − δv, ω_ib = ω̂_ib + δb_g; H is the exact Jacobian of that h(x):
//   ∂/∂δv  = −C_b^s C_n^b
//   ∂/∂ψ   = C_b^s Ĉ_n^b ( [(e^{−ψ} v)×] + [l×][(e^{−ψ} ω_ie)×] ) J_l(−ψ)   (at ψ = 0: C_b^s Ĉ_n^b [v×] + …)
//   ∂/∂δb_g = −C_b^s [l×]
// The position dependence of ω_ie^n (≈1e-11 m/s per metre of lever arm and of error) is dropped.
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/sensor_helpers.hpp>

namespace pntfuse::sensors {

class BodyVelocityProcessor final : public MeasurementProcessor {
 public:
  void configure(const ConfigNode& config) override;
  std::vector<std::string> block_labels() const override { return {ins_.label}; }
  bool generate_model(const Measurement& measurement, const NavSolution& reference,
                      const Eigen::VectorXd& x_touched, MeasurementModel& model) const override;
  bool has_measurement_function() const override { return true; }
  void measurement_function(const NavSolution& reference, const Eigen::VectorXd& x_hat,
                            const Eigen::VectorXd& x, Eigen::VectorXd& h) const override;
  bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                Measurement& out) const override;

 private:
  InsStates ins_;
  Eigen::Vector3d sigma_s_m_s_ = Eigen::Vector3d::Ones();  // per sensor axis
  Eigen::Vector3d lever_arm_b_m_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C_s_b_ = Eigen::Matrix3d::Identity();
};

}  // namespace pntfuse::sensors
