#include "position.hpp"

#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>

namespace pntfuse::sensors {

void PositionProcessor::configure(const ConfigNode& config) {
  sigma_ned_m_ = config.positive_vector("sigma", 3);
  lever_arm_b_m_ = optional_vector3(config, "lever_arm_b");
  ins_ = resolve_ins_block(config, context(), kPosition | (lever_arm_b_m_.isZero() ? 0u : kTilt));
}

bool PositionProcessor::generate_model(const Measurement& measurement, const NavSolution& reference,
                                       const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  const Eigen::Vector3d l_n_ref = reference.C_b_n * lever_arm_b_m_;
  model.H.setZero(3, ins_.size);
  scatter_columns(model.H, 0, ins_.pos, -Eigen::Matrix3d::Identity());
  scatter_columns(model.H, 0, ins_.tilt, d_rotate_d_psi(gather(x_touched, ins_.tilt), l_n_ref));
  model.R.setZero(3, 3);
  model.R.diagonal() = sigma_ned_m_.array().square().matrix();
  if (measurement.z.size() == 0) {
    model.z.resize(0);
    model.h.resize(0);
    return true;
  }
  const Eigen::VectorXd& z = measurement.z;
  model.z = earth::ned_offset_m(reference.lat_rad, reference.lon_rad, reference.alt_m, z[0], z[1], z[2]);
  measurement_function(reference, x_touched, x_touched, model.h);
  return true;
}

// Antenna offset (NED, m) from the reference IMU position implied by the estimate x.
void PositionProcessor::measurement_function(const NavSolution& reference, const Eigen::VectorXd&,
                                             const Eigen::VectorXd& x, Eigen::VectorXd& h) const {
  h = -gather(x, ins_.pos) + exp_so3(gather(x, ins_.tilt)) * (reference.C_b_n * lever_arm_b_m_);
}

bool PositionProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& /*true_touched*/, Rng& rng,
                                 Measurement& out) const {
  Eigen::Vector3d d_ned = truth.C_b_n * lever_arm_b_m_;
  add_gaussian_noise(sigma_ned_m_, rng, d_ned);
  const earth::Geodetic fix = earth::offset_position(truth, d_ned);
  out.t_s = truth.t_s;
  out.z = Eigen::Vector3d(fix.lat_rad, fix.lon_rad, fix.alt_m);
  return true;
}

}  // namespace pntfuse::sensors
