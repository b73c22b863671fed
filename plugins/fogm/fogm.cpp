#include "fogm.hpp"

#include <cmath>
#include <stdexcept>

namespace pntfuse::inertial {

void Fogm::configure(const ConfigNode& config) {
  long n = 1;
  if (config.has("dimension")) {
    n = config.integer("dimension");
    if (n < 1) config.fail("dimension", "expected an integer >= 1, got " + std::to_string(n));
  } else if (config.has("sigma") && config.child("sigma").is_sequence()) {
    n = static_cast<long>(config.child("sigma").size());
  } else if (config.has("tau") && config.child("tau").is_sequence()) {
    n = static_cast<long>(config.child("tau").size());
  }
  const int dim = static_cast<int>(n);
  sigma_ = config.non_negative_vector("sigma", dim);
  tau_s_ = config.positive_vector("tau", dim);
  initial_sigma_ = config.has("initial_sigma") ? config.non_negative_vector("initial_sigma", dim)
                                               : sigma_;
}

std::vector<std::string> Fogm::state_names() const {
  if (sigma_.size() == 1) return {"value"};
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < sigma_.size(); ++i) names.push_back("value_" + std::to_string(i));
  return names;
}

Eigen::MatrixXd Fogm::initial_covariance() const {
  return initial_sigma_.array().square().matrix().asDiagonal();
}

std::optional<ContinuousModel> Fogm::continuous_model(const NavSolution&) const {
  ContinuousModel model;
  model.F = (-tau_s_.cwiseInverse()).asDiagonal();
  model.noise.push_back(
      {"drive", Eigen::MatrixXd((2.0 * sigma_.array().square() / tau_s_.array()).matrix().asDiagonal())});
  return model;
}

void Fogm::generate_dynamics(const NavSolution&, double t_from_s, double t_to_s, bool split_noise,
                             DiscreteDynamics& out) const {
  const double dt_s = t_to_s - t_from_s;
  if (!(dt_s >= 0.0))
    throw std::invalid_argument(label() + ": generate_dynamics needs t_to >= t_from");
  const Eigen::Index n = sigma_.size();
  out.Phi.setZero(n, n);
  out.Qd.setZero(n, n);
  out.Phi.diagonal() = (-dt_s / tau_s_.array()).exp().matrix();
  // 1 − e^{−2Δt/τ} via expm1 keeps full precision for Δt ≪ τ.
  out.Qd.diagonal() = (sigma_.array().square() *
                       -(-2.0 * dt_s / tau_s_.array()).unaryExpr([](double a) { return std::expm1(a); }))
                          .matrix();
  if (split_noise) {
    out.Qd_terms.resize(1);
    out.Qd_terms[0].source = "drive";
    out.Qd_terms[0].Q = out.Qd;
  }
}

}  // namespace pntfuse::inertial
