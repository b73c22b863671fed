#pragma once
// gnss_pseudorange: one row per visible satellite (docs/models/gnss.md), Groves 2nd ed. §9.4,
// §14.3.3 (14.126)-(14.127):
//   ρ_k = |r_k − r_a| + b,   r_a the antenna (IMU position + C_b^n l_b), b the clock_bias (m).
// Over the touched states (INS error block, clock block), with u_k the receiver → satellite line
// of sight in NED at the reference and the corrected antenna offset d(x) = −δp + exp([ψ×]) Ĉ l:
//   H_k = [ u_kᵀ (pos) | −u_kᵀ ∂d/∂ψ (tilt) | 1 (clock_bias) ].
#include <satellite_processor.hpp>

namespace pntfuse::gnss {

class PseudorangeProcessor final : public SatelliteProcessor {
 public:
  void configure(const ConfigNode& config) override;
  bool generate_model(const Measurement& measurement, const NavSolution& reference,
                      const Eigen::VectorXd& x_touched, MeasurementModel& model) const override;
  void measurement_function(const NavSolution& reference, const Eigen::VectorXd& x_hat,
                            const Eigen::VectorXd& x, Eigen::VectorXd& h) const override;
  bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                Measurement& out) const override;

 private:
  // ρ for the PRNs of `prns` from the antenna at NED offset d from `reference`, plus bias
  // (rho: prns.count entries, sized by the caller).
  void ranges(const NavSolution& reference, const Eigen::Vector3d& d_ned, double bias_m, double t_s,
              const PrnList& prns, Eigen::Ref<Eigen::VectorXd> rho) const;
  Eigen::Vector3d lever_arm_b_m_ = Eigen::Vector3d::Zero();
};

}  // namespace pntfuse::gnss
