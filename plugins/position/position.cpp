#include "position.hpp"

#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>

namespace pntfuse::sensors {

void PositionProcessor::configure(const ConfigNode& config) {
  sigma_ned_m_ = config.positive_vector("sigma", 3);
  lever_arm_b_m_ = optional_vector3(config, "lever_arm_b");
  ins_ = resolve_ins_block(config, context(), kPosition | (lever_arm_b_m_.isZero() ? 0u : kTilt));
}

std::optional<MeasurementModel> PositionProcessor::generate_model(
    const Measurement& measurement, const NavSolution& reference,
    const Eigen::VectorXd& x_touched) const {
  const InsStates ins = ins_;
  const Eigen::Vector3d l_n_ref = reference.C_b_n * lever_arm_b_m_;
  // Antenna offset (NED, m) from the reference IMU position implied by the estimate x.
  auto h_of_x = [ins, l_n_ref](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return -gather(x, ins.pos) + exp_so3(gather(x, ins.tilt)) * l_n_ref;
  };
  MeasurementModel model;
  model.H = Eigen::MatrixXd::Zero(3, ins.size);
  scatter_columns(model.H, 0, ins.pos, -Eigen::Matrix3d::Identity());
  scatter_columns(model.H, 0, ins.tilt, d_rotate_d_psi(gather(x_touched, ins.tilt), l_n_ref));
  model.R = sigma_ned_m_.array().square().matrix().asDiagonal();
  if (measurement.z.size() > 0) {
    const Eigen::VectorXd& z = measurement.z;
    model.z = earth::ned_offset_m(reference.lat_rad, reference.lon_rad, reference.alt_m, z[0], z[1], z[2]);
    model.h = h_of_x(x_touched);
  }
  model.h_of_x = std::move(h_of_x);
  return model;
}

std::optional<Measurement> PositionProcessor::simulate(const NavSolution& truth,
                                                       const Eigen::VectorXd& /*true_touched*/,
                                                       Rng& rng) const {
  const Eigen::Vector3d d_ned = truth.C_b_n * lever_arm_b_m_ + gaussian_noise(sigma_ned_m_, rng);
  const earth::Geodetic fix = earth::offset_position(truth, d_ned);
  Measurement m;
  m.t_s = truth.t_s;
  m.z = Eigen::Vector3d(fix.lat_rad, fix.lon_rad, fix.alt_m);
  return m;
}

}  // namespace pntfuse::sensors
