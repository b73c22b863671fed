#include "ekf.hpp"

#include <pntfuse/kalman.hpp>

namespace pntfuse::fusion {

void Ekf::configure(const ConfigNode&) {}

void Ekf::do_propagate(const DiscreteDynamics& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                       Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) {
  if (joint.propagate) {
    joint.propagate->evaluate(x, x_out);
  } else {
    x_out.noalias() = joint.Phi * x;
  }
  propagate_covariance(joint.Phi, joint.Qd, P, work_, P_out);
}

void Ekf::do_update(const MeasurementModel& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                    Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out, UpdateResult& out) {
  const Eigen::MatrixXd& H = joint.H;
  const auto m = static_cast<std::size_t>(H.rows());
  if (scratch_.size() <= m) scratch_.resize(m + 1);
  Scratch& w = scratch_[m];
  product_transposed(P, H, w.PHt);  // P Hᵀ, n x m, over the non-zeros of H
  w.Kt = w.PHt.transpose();          // H P (P symmetric), m x n
  out.S = joint.R;
  add_product_transposed(w.Kt, H, 1.0, out.S);  // + H P Hᵀ
  symmetrize(out.S);
  factor_innovation(out.S, w.llt);
  solve_gain(w.llt, w.PHt, w.Kt, out.K);

  // Joseph form evaluated through the rank-m structure of K H (4 m n² instead of 2 n³ flops):
  // W = (I − K H) P = P − K (P Hᵀ)ᵀ;  W (I − K H)ᵀ + K R Kᵀ = W − (W Hᵀ − K R) Kᵀ (R symmetric).
  P_out = P;
  add_product_transposed(out.K, w.PHt, -1.0, P_out);
  product_transposed(P_out, H, w.WHt);
  add_product_transposed(out.K, joint.R, -1.0, w.WHt);
  add_product_transposed(w.WHt, out.K, -1.0, P_out);
  apply_gain(joint, joint.h, out, x, x_out);
}

}  // namespace pntfuse::fusion
