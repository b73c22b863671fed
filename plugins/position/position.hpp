#pragma once
// GNSS position fix: measurement (lat_rad, lon_rad, alt_m) of the antenna at lever arm l_b
// from the IMU. Internally z and h are NED metres from the reference IMU position in the chart
// of earth::ned_offset_m, so R is diag(σ_N², σ_E², σ_D²) and the numerics stay conditioned:
//   h(x) = −δp + exp([ψ×]) Ĉ_b^n l_b,  H = [−I | −[(C l)×] J_l(ψ)] on (pos, tilt).
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/sensor_helpers.hpp>

namespace pntfuse::sensors {

class PositionProcessor final : public MeasurementProcessor {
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
  Eigen::Vector3d sigma_ned_m_ = Eigen::Vector3d::Ones();
  Eigen::Vector3d lever_arm_b_m_ = Eigen::Vector3d::Zero();
};

}  // namespace pntfuse::sensors
