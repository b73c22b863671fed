#include "ned_velocity.hpp"

namespace pntfuse::sensors {

void NedVelocityProcessor::configure(const ConfigNode& config) {
  sigma_ned_m_s_ = config.positive_vector("sigma", 3);
  ins_ = resolve_ins_block(config, context(), kVelocity);
}

bool NedVelocityProcessor::generate_model(const Measurement& measurement, const NavSolution& reference,
                                          const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  model.H.setZero(3, ins_.size);
  scatter_columns(model.H, 0, ins_.vel, -Eigen::Matrix3d::Identity());
  model.R.setZero(3, 3);
  model.R.diagonal() = sigma_ned_m_s_.array().square().matrix();
  set_measurement(*this, measurement, reference, x_touched, model);
  return true;
}

void NedVelocityProcessor::measurement_function(const NavSolution& reference, const Eigen::VectorXd&,
                                                const Eigen::VectorXd& x, Eigen::VectorXd& h) const {
  h = reference.v_ned - gather(x, ins_.vel);
}

bool NedVelocityProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& /*true_touched*/, Rng& rng,
                                    Measurement& out) const {
  out.t_s = truth.t_s;
  out.z = truth.v_ned;
  add_gaussian_noise(sigma_ned_m_s_, rng, out.z);
  return true;
}

}  // namespace pntfuse::sensors
