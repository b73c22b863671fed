#pragma once
// Unscented Kalman filter over the joint state: scaled unscented transform with 2n+1 sigma
// points (Julier 2002 "The scaled unscented transformation"; weights as in Wan & van der Merwe
// 2000, §3): λ = α²(n+κ) − n, W0m = λ/(n+λ), W0c = W0m + 1 − α² + β, Wi = 1/(2(n+λ)),
// χ = x̂, x̂ ± √(n+λ) columns of a square root of P.
//
// Options (`fusion.options`, all optional):
//   alpha (> 0, default 1), beta (>= 0, default 2), kappa (default 0; n + kappa must be > 0).
// Why alpha = 1, kappa = 0 by default: the textbook α = 1e-3 makes W0c ≈ −1e6 and W0m ≈ −1e6,
// so P is a difference of huge terms; for error states spanning 1e-8 rad/s to 1e3 m this
// cancellation loses all precision and P can turn indefinite. With α = 1, κ = 0 all weights are
// >= 0 (W0m = 0, W0c = β = 2, optimal for Gaussian priors), so the propagated P is a positive
// combination of outer products and stays PSD; the points sit at ±√n σ. κ = 3 − n (Julier's
// choice, fourth moments matched) gives a negative W0 for n > 3 and is available as an option.
//
// Propagation: through the joint propagate function when present (sigma points), else the
// exact unscented transform of the linear map, x ← Φ x, P ← Φ P Φᵀ + Qd. Update: through
// h_of_x when present, else through h + H (x − x̂); K = P_xz S⁻¹, P ← P − K S Kᵀ.
// Square root of P: Cholesky, with a symmetric eigen-decomposition fallback for singular P
// (e.g. zero initial position sigma); P with an eigenvalue below −1e-9·max is a breakdown.
#include <pntfuse/fusion_strategy.hpp>

#include <Eigen/Cholesky>

#include <vector>

namespace pntfuse::fusion {

class Ukf final : public FusionStrategy {
 public:
  void configure(const ConfigNode& config) override;

  double alpha() const { return alpha_; }
  double beta() const { return beta_; }
  double kappa() const { return kappa_; }

 private:
  void do_propagate(const DiscreteDynamics& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                    Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) override;
  void do_update(const MeasurementModel& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                 Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out, UpdateResult& out) override;
  std::unique_ptr<FusionStrategy> do_clone() const override { return std::make_unique<Ukf>(*this); }

  struct Weights {
    double mean0, cov0, other, gamma;  // W0m, W0c, Wi, √(n+λ)
  };
  Weights weights(Eigen::Index n) const;
  // dX_ = columns ±γ S_i (n x 2n), S Sᵀ = P.
  void sigma_offsets(const Eigen::MatrixXd& P, double gamma);

  // Unscented moments of a transformed set of sigma points (m rows).
  struct Moments {
    Eigen::VectorXd mean;  // m
    Eigen::MatrixXd dev;   // m x 2n, deviations of the outer points from the mean
    Eigen::VectorXd dev0;  // m, deviation of the centre point
  };
  // Workspaces per output size m (measurement rows; n for the propagation), kept across calls
  // so that a warm filter allocates nothing.
  struct Scratch {
    Eigen::VectorXd y0, y;         // m
    Eigen::MatrixXd D;             // m x 2n
    Moments moments;
    Eigen::MatrixXd Pxz, KS;       // n x m
    Eigen::MatrixXd Kt;            // m x n
    Eigen::LLT<Eigen::MatrixXd> llt;
  };
  Scratch& scratch(Eigen::Index m);

  double alpha_ = 1.0;
  double beta_ = 2.0;
  double kappa_ = 0.0;
  Eigen::MatrixXd work_, dX_;
  Eigen::VectorXd point_;
  Eigen::LLT<Eigen::MatrixXd> p_llt_;
  std::vector<Scratch> scratch_;
};

}  // namespace pntfuse::fusion
