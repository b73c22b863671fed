#pragma once
// fogm: first-order Gauss-Markov random process of dimension n ≥ 1 (sensor / map biases, ...).
//
// States: `value` (n = 1) or `value_0` … `value_{n−1}`, in the process's own unit.
// Model per component: ẋ = −x/τ + w, E[w w] = 2σ²/τ δ(t) (noise term `drive`), steady-state
// variance σ². Exact discretization: Φ = e^{−Δt/τ}, Qd = σ² (1 − e^{−2Δt/τ})
// (Maybeck, Stochastic Models, Estimation and Control vol. 1, §4.11; Groves 2nd ed. §B.4.3).
//
// Configuration:
//   sigma          steady-state σ, scalar or n-list, ≥ 0
//   tau            correlation time τ (s), scalar or n-list, > 0
//   dimension      n (optional; default: the length of sigma or tau when either is a list, else 1)
//   initial_sigma  σ of the initial value (optional, default sigma); initial term `initial`
#include <pntfuse/state_block.hpp>

namespace pntfuse::inertial {

class Fogm final : public StateBlock {
 public:
  void configure(const ConfigNode& config) override;
  std::vector<std::string> state_names() const override;
  Eigen::MatrixXd initial_covariance() const override;
  std::optional<ContinuousModel> continuous_model(const NavSolution& reference) const override;
  void generate_dynamics(const NavSolution& reference, double t_from_s, double t_to_s, bool split_noise,
                         DiscreteDynamics& out) const override;

  const Eigen::VectorXd& sigma() const { return sigma_; }
  const Eigen::VectorXd& tau_s() const { return tau_s_; }

 private:
  Eigen::VectorXd sigma_ = Eigen::VectorXd::Zero(1);
  Eigen::VectorXd tau_s_ = Eigen::VectorXd::Ones(1);
  Eigen::VectorXd initial_sigma_ = Eigen::VectorXd::Zero(1);
};

}  // namespace pntfuse::inertial
