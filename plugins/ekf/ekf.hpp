#pragma once
// Extended Kalman filter over the joint error state (Groves 2nd ed. ch. 3; Joseph
// ("stabilized") covariance update, Brown & Hwang 4th ed. §4.2), valid for any gain K and
// keeping P symmetric positive semi-definite under rounding where P − K H P does not.
// Options: none (a `fusion.options` node, if any, is left unread, so its keys are reported).
#include <pntfuse/fusion_strategy.hpp>
#include <pntfuse/kalman.hpp>

#include <vector>

namespace pntfuse::fusion {

class Ekf final : public FusionStrategy {
 public:
  void configure(const ConfigNode& config) override;

 private:
  // x⁺ = propagate(x) when given, else Φ x;  P⁺ = Φ P Φᵀ + Qd.
  void do_propagate(const DiscreteDynamics& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                    Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) override;
  // K = P Hᵀ S⁻¹ (Cholesky solve), S = H P Hᵀ + R; x⁺ = x + K (z − h) when z is given;
  // P⁺ = (I − K H) P (I − K H)ᵀ + K R Kᵀ (joseph_update).
  void do_update(const MeasurementModel& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                 Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out, UpdateResult& out) override;
  std::unique_ptr<FusionStrategy> do_clone() const override { return std::make_unique<Ekf>(*this); }

  // Scratch, reused across calls (kalman.hpp): updates keep one set per measurement size m, so
  // a schedule mixing 1- and 3-row measurements allocates nothing once each size has been seen.
  Eigen::MatrixXd work_;
  std::vector<JosephWorkspace> work_update_;  // indexed by m
};

}  // namespace pntfuse::fusion
