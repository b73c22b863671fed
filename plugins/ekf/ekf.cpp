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
  w.PHt.noalias() = P * H.transpose();  // n x m
  out.S = joint.R;
  out.S.noalias() += H * w.PHt;
  symmetrize(out.S);
  factor_innovation(out.S, w.llt);
  solve_gain(w.llt, w.PHt, w.Kt, out.K);

  // Joseph form evaluated through the rank-m structure of K H (4 m n² instead of 2 n³ flops):
  // W = (I − K H) P = P − K (P Hᵀ)ᵀ;  W (I − K H)ᵀ + K R Kᵀ = W − (W Hᵀ − K R) Kᵀ.
  P_out = P;
  P_out.noalias() -= out.K * w.PHt.transpose();
  w.WHt.noalias() = P_out * H.transpose();
  w.WHt.noalias() -= out.K * joint.R;
  P_out.noalias() -= w.WHt * out.K.transpose();
  apply_gain(joint, joint.h, out, x, x_out);
}

}  // namespace pntfuse::fusion
