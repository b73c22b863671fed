#include "toy_models.hpp"

#include <Eigen/Cholesky>

namespace pntfuse::toy {
namespace {

Eigen::VectorXd gaussian(Eigen::Index n, Rng& rng) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = normal(rng);
  return v;
}

}  // namespace

ConstantVelocityBlock::ConstantVelocityBlock(int dims, double sigma_pos_m, double sigma_vel_mps,
                                             std::vector<std::pair<std::string, double>> noise,
                                             bool with_propagate)
    : dims_(dims), sigma_pos_m_(sigma_pos_m), sigma_vel_mps_(sigma_vel_mps), noise_(std::move(noise)),
      with_propagate_(with_propagate) {}

std::vector<std::string> ConstantVelocityBlock::state_names() const {
  if (dims_ == 1) return {"pos", "vel"};
  std::vector<std::string> names;
  for (int i = 0; i < dims_; ++i) names.push_back("pos_" + std::to_string(i));
  for (int i = 0; i < dims_; ++i) names.push_back("vel_" + std::to_string(i));
  return names;
}

Eigen::MatrixXd ConstantVelocityBlock::initial_covariance() const {
  Eigen::VectorXd var(2 * dims_);
  var << Eigen::VectorXd::Constant(dims_, sigma_pos_m_ * sigma_pos_m_),
      Eigen::VectorXd::Constant(dims_, sigma_vel_mps_ * sigma_vel_mps_);
  return var.asDiagonal();
}

Eigen::MatrixXd ConstantVelocityBlock::transition(double dt_s) const {
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(2 * dims_, 2 * dims_);
  Phi.topRightCorner(dims_, dims_) = dt_s * Eigen::MatrixXd::Identity(dims_, dims_);
  return Phi;
}

void ConstantVelocityBlock::generate_dynamics(const NavSolution&, double t_from_s, double t_to_s, bool split_noise,
                                              DiscreteDynamics& out) const {
  const double dt = t_to_s - t_from_s;
  const int d = dims_;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(d, d);
  out.Phi = transition(dt);
  Eigen::MatrixXd unit(2 * d, 2 * d);
  unit << dt * dt * dt / 3.0 * I, dt * dt / 2.0 * I, dt * dt / 2.0 * I, dt * I;
  out.Qd = Eigen::MatrixXd::Zero(2 * d, 2 * d);
  if (split_noise) out.Qd_terms.clear();
  for (const auto& [source, q] : noise_) {
    out.Qd += q * unit;
    if (split_noise) out.Qd_terms.push_back(NoiseTerm{source, q * unit});
  }
}

void ConstantVelocityBlock::propagate_state(const NavSolution&, double t_from_s, double t_to_s,
                                            const Eigen::VectorXd& x_from, Eigen::VectorXd& x_to) const {
  x_to = transition(t_to_s - t_from_s) * x_from;
}

Eigen::MatrixXd RandomWalkBlock::initial_covariance() const {
  return Eigen::MatrixXd::Constant(1, 1, sigma0_ * sigma0_);
}

std::optional<ContinuousModel> RandomWalkBlock::continuous_model(const NavSolution&) const {
  return ContinuousModel{Eigen::MatrixXd::Zero(1, 1), {NoiseTerm{"drift", Eigen::MatrixXd::Constant(1, 1, q_)}}};
}

void GenericBlock::generate_dynamics(const NavSolution&, double, double, bool split_noise,
                                     DiscreteDynamics& out) const {
  if (before_dynamics) before_dynamics();
  out.Phi = Phi;
  const auto n = static_cast<Eigen::Index>(names.size());
  out.Qd = Eigen::MatrixXd::Zero(n, n);
  for (const NoiseTerm& t : terms) out.Qd += t.Q;
  if (split_noise) out.Qd_terms = terms;
}

bool LinearProcessor::generate_model(const Measurement& measurement, const NavSolution&,
                                     const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  last_x_touched = x_touched;
  model.H = H_;
  model.R = R_;
  model.z = measurement.z;
  if (measurement.z.size() != 0) {
    model.h = H_ * x_touched;
  } else {
    model.h.resize(0);
  }
  if (tamper) tamper(model);
  return true;
}

void LinearProcessor::measurement_function(const NavSolution&, const Eigen::VectorXd&, const Eigen::VectorXd& x,
                                           Eigen::VectorXd& h) const {
  h = H_ * x;
  if (tamper_h) tamper_h(h);
}

bool LinearProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                               Measurement& out) const {
  const Eigen::MatrixXd L = R_.llt().matrixL();
  out = Measurement{truth.t_s, H_ * true_touched + L * gaussian(R_.rows(), rng)};
  return true;
}

Eigen::VectorXd RangeProcessor::ranges(const Eigen::VectorXd& x) const {
  Eigen::VectorXd r(beacons_.size());
  for (std::size_t i = 0; i < beacons_.size(); ++i) r(i) = (x.head<2>() - beacons_[i]).norm();
  return r;
}

bool RangeProcessor::generate_model(const Measurement& measurement, const NavSolution&,
                                    const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  const Eigen::Index m = static_cast<Eigen::Index>(beacons_.size());
  model.H = Eigen::MatrixXd::Zero(m, x_touched.size());
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Vector2d d = x_touched.head<2>() - beacons_[i];
    model.H.row(i).head<2>() = d.transpose() / d.norm();
  }
  model.R = sigma_m_ * sigma_m_ * Eigen::MatrixXd::Identity(m, m);
  model.z = measurement.z;
  if (measurement.z.size() != 0) {
    model.h = ranges(x_touched);
  } else {
    model.h.resize(0);
  }
  return true;
}

bool RangeProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                              Measurement& out) const {
  out = Measurement{truth.t_s, ranges(true_touched) + sigma_m_ * gaussian(beacons_.size(), rng)};
  return true;
}

}  // namespace pntfuse::toy
