#include "ukf.hpp"

#include <pntfuse/kalman.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pntfuse::fusion {
namespace {

// Unscented moments of y = f(x) from f at the centre (y0) and the offsets D_i = f(x̂ + dX_i) − y0
// (m x 2n), into `out` (reused). Differences from the centre keep precision when |y| ≫ its
// spread.
template <class Weights, class Moments>
void moments(const Eigen::VectorXd& y0, const Eigen::MatrixXd& D, const Weights& w, Moments& out) {
  // shift = Σ Wi D_i (W0m + 2n Wi = 1), summed over ± pairs so that a linear f gives exactly f(x̂).
  const Eigen::Index n = D.cols() / 2;
  out.dev0 = -w.other * (D.leftCols(n) + D.rightCols(n)).rowwise().sum();  // −shift
  out.mean = y0 - out.dev0;
  out.dev = D.colwise() + out.dev0;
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

void Ukf::sigma_offsets(const Eigen::MatrixXd& P, double gamma) {
  const Eigen::Index n = P.rows();
  dX_.resize(n, 2 * n);
  p_llt_.compute(P);
  if (p_llt_.info() == Eigen::Success) {
    dX_.leftCols(n) = p_llt_.matrixL();
    dX_.leftCols(n) *= gamma;
  } else {  // singular P (e.g. a zero initial sigma): rare, allocates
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
    dX_.leftCols(n) = gamma * (eig.eigenvectors() * values.cwiseMax(0.0).cwiseSqrt().asDiagonal());
  }
  dX_.rightCols(n) = -dX_.leftCols(n);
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
  sigma_offsets(P, w.gamma);
  Scratch& s = scratch(n);  // measurement-size scratch reused for the state (m = n)
  joint.propagate->evaluate(x, s.y0);
  if (s.y0.size() != n) throw std::invalid_argument("propagate: the propagate function returned the wrong size");
  s.D.resize(n, 2 * n);
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    point_ = x + dX_.col(i);
    joint.propagate->evaluate(point_, s.y);
    s.D.col(i) = s.y - s.y0;
  }
  moments(s.y0, s.D, w, s.moments);
  P_out = joint.Qd;
  P_out.noalias() += w.other * (s.moments.dev * s.moments.dev.transpose());
  P_out.noalias() += w.cov0 * (s.moments.dev0 * s.moments.dev0.transpose());
  x_out = s.moments.mean;
}

Ukf::Scratch& Ukf::scratch(Eigen::Index m) {
  const auto k = static_cast<std::size_t>(m);
  if (scratch_.size() <= k) scratch_.resize(k + 1);
  return scratch_[k];
}

void Ukf::do_update(const MeasurementModel& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                    Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out, UpdateResult& out) {
  const Eigen::Index n = x.size();
  const Eigen::Index m = joint.H.rows();
  const Weights w = weights(n);
  sigma_offsets(P, w.gamma);

  Scratch& s = scratch(m);
  s.D.resize(m, 2 * n);
  if (joint.h_of_x) {
    joint.h_of_x->evaluate(x, s.y0);
    if (s.y0.size() != m) throw std::invalid_argument("update: h_of_x returned the wrong size");
    for (Eigen::Index i = 0; i < 2 * n; ++i) {
      point_ = x + dX_.col(i);
      joint.h_of_x->evaluate(point_, s.y);
      s.D.col(i) = s.y - s.y0;
    }
  } else {
    if (joint.h.size() != 0) {
      s.y0 = joint.h;
    } else {
      s.y0.setZero(m);
    }
    s.D.noalias() = joint.H * dX_;
  }
  moments(s.y0, s.D, w, s.moments);

  out.S = joint.R;
  out.S.noalias() += w.other * (s.moments.dev * s.moments.dev.transpose());
  out.S.noalias() += w.cov0 * (s.moments.dev0 * s.moments.dev0.transpose());
  symmetrize(out.S);
  factor_innovation(out.S, s.llt);
  // P_xz = Σ Wi dX_i dZ_iᵀ (the centre point has no state deviation).
  s.Pxz.noalias() = w.other * (dX_ * s.moments.dev.transpose());  // n x m
  solve_gain(s.llt, s.Pxz, s.Kt, out.K);

  P_out = P;
  s.KS.noalias() = out.K * out.S;
  P_out.noalias() -= s.KS * out.K.transpose();
  apply_gain(joint, s.moments.mean, out, x, x_out);
}

}  // namespace pntfuse::fusion
