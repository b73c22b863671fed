#include "ekf.hpp"

#include <pntfuse/kalman.hpp>

namespace pntfuse::fusion {

void Ekf::configure(const ConfigNode&) {}

void Ekf::do_propagate(const DiscreteDynamics& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                       Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) {
  if (joint.propagate) {
    x_out = joint.propagate(x);
  } else {
    x_out.noalias() = joint.Phi * x;
  }
  propagate_covariance(joint.Phi, joint.Qd, P, work_, P_out);
}

UpdateResult Ekf::do_update(const MeasurementModel& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                            Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) {
  const Eigen::MatrixXd& H = joint.H;
  UpdateResult out;
  PHt_.noalias() = P * H.transpose();  // n x m
  out.S = joint.R;
  out.S.noalias() += H * PHt_;
  symmetrize(out.S);
  const Eigen::LLT<Eigen::MatrixXd> llt = factor_innovation(out.S);
  out.K = llt.solve(PHt_.transpose()).transpose();  // S symmetric: K = (S⁻¹ H P)ᵀ

  // Joseph form evaluated through the rank-m structure of K H (4 m n² instead of 2 n³ flops):
  // W = (I − K H) P = P − K (P Hᵀ)ᵀ;  W (I − K H)ᵀ + K R Kᵀ = W − (W Hᵀ − K R) Kᵀ.
  P_out = P;
  P_out.noalias() -= out.K * PHt_.transpose();
  WHt_.noalias() = P_out * H.transpose();
  WHt_.noalias() -= out.K * joint.R;
  P_out.noalias() -= WHt_ * out.K.transpose();
  apply_gain(joint, joint.h, out, x, x_out);
  return out;
}

}  // namespace pntfuse::fusion
