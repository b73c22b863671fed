#include "ukf.hpp"

#include <pntfuse/kalman.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pntfuse::fusion {
namespace {

// Unscented moments of y = f(x) from f at the centre (y0) and the offsets D_i = f(x̂ + dX_i) − y0
// (m x 2n). Differences from the centre keep precision when |y| ≫ its spread.
struct Moments {
  Eigen::VectorXd mean;   // m
  Eigen::MatrixXd dev;    // m x 2n, deviations of the outer points from the mean
  Eigen::VectorXd dev0;   // m, deviation of the centre point
};

template <class Weights>
Moments moments(const Eigen::VectorXd& y0, const Eigen::MatrixXd& D, const Weights& w) {
  Moments out;
  // Σ Wi D_i (W0m + 2n Wi = 1), summed over ± pairs so that a linear f gives exactly f(x̂).
  const Eigen::Index n = D.cols() / 2;
  const Eigen::VectorXd shift = w.other * (D.leftCols(n) + D.rightCols(n)).rowwise().sum();
  out.mean = y0 + shift;
  out.dev = D.colwise() - shift;
  out.dev0 = -shift;
  return out;
}

}  // namespace

void Ukf::configure(const ConfigNode& config) {
  alpha_ = config.positive("alpha", 1.0);
  beta_ = config.non_negative("beta", 2.0);
  kappa_ = config.number("kappa", 0.0);
}

Ukf::Weights Ukf::weights(Eigen::Index n) const {
  const double nk = static_cast<double>(n) + kappa_;
  if (!(nk > 0.0)) {
    std::ostringstream msg;
    msg << "fusion.options.kappa = " << kappa_ << " with " << n
        << " states gives n + kappa <= 0; the unscented transform needs n + kappa > 0";
    throw std::runtime_error(msg.str());
  }
  const double n_plus_lambda = alpha_ * alpha_ * nk;
  const double lambda = n_plus_lambda - static_cast<double>(n);
  Weights w;
  w.mean0 = lambda / n_plus_lambda;
  w.cov0 = w.mean0 + 1.0 - alpha_ * alpha_ + beta_;
  w.other = 0.5 / n_plus_lambda;
  w.gamma = std::sqrt(n_plus_lambda);
  return w;
}

Eigen::MatrixXd Ukf::sigma_offsets(const Eigen::MatrixXd& P, double gamma) {
  const Eigen::Index n = P.rows();
  Eigen::MatrixXd root;
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  if (llt.info() == Eigen::Success) {
    root = llt.matrixL();
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(P);
    if (eig.info() != Eigen::Success)
      throw std::runtime_error("numerical breakdown: eigen-decomposition of the state covariance failed");
    const Eigen::VectorXd& values = eig.eigenvalues();  // ascending
    const double tol = 1e-9 * std::max(values(n - 1), 0.0);
    if (values(0) < -tol) {
      std::ostringstream msg;
      msg << "numerical breakdown: state covariance is not positive semi-definite (smallest "
             "eigenvalue "
          << values(0) << ", largest " << values(n - 1) << ")";
      throw std::runtime_error(msg.str());
    }
    root = eig.eigenvectors() * values.cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  Eigen::MatrixXd offsets(n, 2 * n);
  offsets.leftCols(n) = gamma * root;
  offsets.rightCols(n) = -offsets.leftCols(n);
  return offsets;
}

void Ukf::do_propagate(const DiscreteDynamics& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                       Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) {
  if (!joint.propagate) {
    x_out.noalias() = joint.Phi * x;
    propagate_covariance(joint.Phi, joint.Qd, P, work_, P_out);
    return;
  }
  const Eigen::Index n = x.size();
  const Weights w = weights(n);
  const Eigen::MatrixXd dX = sigma_offsets(P, w.gamma);
  Eigen::VectorXd y0, point, y;
  joint.propagate->evaluate(x, y0);
  if (y0.size() != n) throw std::invalid_argument("propagate: the propagate function returned the wrong size");
  Eigen::MatrixXd D(n, 2 * n);
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    point = x + dX.col(i);
    joint.propagate->evaluate(point, y);
    D.col(i) = y - y0;
  }
  const Moments mo = moments(y0, D, w);
  P_out = joint.Qd;
  P_out.noalias() += w.other * (mo.dev * mo.dev.transpose());
  P_out.noalias() += w.cov0 * (mo.dev0 * mo.dev0.transpose());
  x_out = mo.mean;
}

void Ukf::do_update(const MeasurementModel& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                    Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out, UpdateResult& out) {
  const Eigen::Index n = x.size();
  const Eigen::Index m = joint.H.rows();
  const Weights w = weights(n);
  const Eigen::MatrixXd dX = sigma_offsets(P, w.gamma);

  Eigen::VectorXd z0;
  Eigen::MatrixXd D(m, 2 * n);
  if (joint.h_of_x) {
    joint.h_of_x->evaluate(x, z0);
    if (z0.size() != m) throw std::invalid_argument("update: h_of_x returned the wrong size");
    Eigen::VectorXd point, z;
    for (Eigen::Index i = 0; i < 2 * n; ++i) {
      point = x + dX.col(i);
      joint.h_of_x->evaluate(point, z);
      D.col(i) = z - z0;
    }
  } else {
    z0 = joint.h.size() != 0 ? joint.h : Eigen::VectorXd::Zero(m);
    D.noalias() = joint.H * dX;
  }
  const Moments mo = moments(z0, D, w);

  out.S = joint.R;
  out.S.noalias() += w.other * (mo.dev * mo.dev.transpose());
  out.S.noalias() += w.cov0 * (mo.dev0 * mo.dev0.transpose());
  symmetrize(out.S);
  Eigen::LLT<Eigen::MatrixXd> llt;
  factor_innovation(out.S, llt);
  // P_xz = Σ Wi dX_i dZ_iᵀ (the centre point has no state deviation).
  const Eigen::MatrixXd Pxz = w.other * (dX * mo.dev.transpose());  // n x m
  Eigen::MatrixXd Kt;
  solve_gain(llt, Pxz, Kt, out.K);

  P_out = P;
  work_.noalias() = out.K * out.S;
  P_out.noalias() -= work_ * out.K.transpose();
  apply_gain(joint, mo.mean, out, x, x_out);
}

}  // namespace pntfuse::fusion
