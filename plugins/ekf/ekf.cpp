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
  const auto m = static_cast<std::size_t>(joint.H.rows());
  if (work_update_.size() <= m) work_update_.resize(m + 1);
  joseph_update(P, joint.H, joint.R, work_update_[m], out, P_out);
  apply_gain(joint, joint.h, out, x, x_out);
}

}  // namespace pntfuse::fusion
