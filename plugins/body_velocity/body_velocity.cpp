#include "body_velocity.hpp"

#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>

#include <cmath>

namespace pntfuse::sensors {

namespace {

// Noise-free measurement for attitude C_b_n, velocity v_ned, body rate omega_ib_b at lat_rad.
Eigen::Vector3d predict(const Eigen::Matrix3d& C_s_b, const Eigen::Vector3d& lever_arm_b_m,
                        const Eigen::Matrix3d& C_b_n, const Eigen::Vector3d& v_ned,
                        const Eigen::Vector3d& omega_ib_b, double lat_rad) {
  const Eigen::Matrix3d C_n_b = C_b_n.transpose();
  const Eigen::Vector3d omega_eb_b = omega_ib_b - C_n_b * earth::omega_ie_n(lat_rad);
  return C_s_b.transpose() * (C_n_b * v_ned + omega_eb_b.cross(lever_arm_b_m));
}

}  // namespace

void BodyVelocityProcessor::configure(const ConfigNode& config) {
  sigma_s_m_s_ = config.positive_vector("sigma", 3);
  lever_arm_b_m_ = optional_vector3(config, "lever_arm_b");
  const Eigen::Vector3d rpy_rad = optional_vector3(config, "sensor_rotation_rpy_deg") * (M_PI / 180.0);
  C_s_b_ = dcm_from_euler(rpy_rad.x(), rpy_rad.y(), rpy_rad.z());
  ins_ = resolve_ins_block(config, context(), kVelocity | kTilt);
}

bool BodyVelocityProcessor::generate_model(const Measurement& measurement, const NavSolution& reference,
                                           const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  const Eigen::Vector3d psi = gather(x_touched, ins_.tilt);
  const Eigen::Vector3d v_ned = reference.v_ned - gather(x_touched, ins_.vel);
  const Eigen::Matrix3d C_b_s = C_s_b_.transpose();
  const Eigen::Matrix3d C_n_b_ref = reference.C_b_n.transpose();
  const Eigen::Matrix3d L = skew(lever_arm_b_m_);
  const Eigen::Vector3d omega_ie_n = earth::omega_ie_n(reference.lat_rad);

  model.H.setZero(3, ins_.size);
  // C_n^b(ψ) a = Ĉ_n^b exp(ψ)ᵀ a; the Earth-rate part enters u as l × (C_n^b ω_ie).
  scatter_columns(model.H, 0, ins_.vel, -C_b_s * C_n_b_ref * exp_so3(-psi));
  scatter_columns(model.H, 0, ins_.tilt,
                  C_b_s * (C_n_b_ref * d_rotate_transposed_d_psi(psi, v_ned) +
                           L * C_n_b_ref * d_rotate_transposed_d_psi(psi, omega_ie_n)));
  scatter_columns(model.H, 0, ins_.gyro_bias, -C_b_s * L);
  model.R.setZero(3, 3);
  model.R.diagonal() = sigma_s_m_s_.array().square().matrix();
  set_measurement(*this, measurement, reference, x_touched, model);
  return true;
}

void BodyVelocityProcessor::measurement_function(const NavSolution& reference, const Eigen::VectorXd&,
                                                 const Eigen::VectorXd& x, Eigen::VectorXd& h) const {
  h = predict(C_s_b_, lever_arm_b_m_, exp_so3(gather(x, ins_.tilt)) * reference.C_b_n,
              reference.v_ned - gather(x, ins_.vel), reference.omega_ib_b + gather(x, ins_.gyro_bias),
              reference.lat_rad);
}

bool BodyVelocityProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& /*true_touched*/, Rng& rng,
                                     Measurement& out) const {
  out.t_s = truth.t_s;
  out.z = predict(C_s_b_, lever_arm_b_m_, truth.C_b_n, truth.v_ned, truth.omega_ib_b, truth.lat_rad);
  add_gaussian_noise(sigma_s_m_s_, rng, out.z);
  return true;
}

}  // namespace pntfuse::sensors
