#include "altitude.hpp"

namespace pntfuse::sensors {

void AltitudeProcessor::configure(const ConfigNode& config) {
  sigma_m_ = config.positive_vector("sigma", 1);
  ins_ = resolve_ins_block(config, context(), kPosition);
}

bool AltitudeProcessor::generate_model(const Measurement& measurement, const NavSolution& reference,
                                       const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  model.H.setZero(1, ins_.size);
  model.H(0, ins_.pos[2]) = 1.0;
  model.R.setConstant(1, 1, sigma_m_[0] * sigma_m_[0]);
  set_measurement(*this, measurement, reference, x_touched, model);
  return true;
}

void AltitudeProcessor::measurement_function(const NavSolution& reference, const Eigen::VectorXd&,
                                             const Eigen::VectorXd& x, Eigen::VectorXd& h) const {
  h.setConstant(1, reference.alt_m + x[ins_.pos[2]]);
}

bool AltitudeProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& /*true_touched*/, Rng& rng,
                                 Measurement& out) const {
  out.t_s = truth.t_s;
  out.z.setConstant(1, truth.alt_m);
  add_gaussian_noise(sigma_m_, rng, out.z);
  return true;
}

}  // namespace pntfuse::sensors
