#pragma once
// gnss_pseudorange_rate: one Doppler-derived range-rate row per visible satellite
// (docs/models/gnss.md), Groves 2nd ed. §9.4, §14.3.3 (14.128)-(14.129):
//   ρ̇_k = u_k · (v_k − v_r) + d,   v_r = C_n^e v_ned (receiver, ECEF), d the clock_drift (m/s).
// With the corrected receiver p − δp, v − δv, w_k = v_k − v_r (ECEF), range r_k:
//   ∂/∂δv = u_k,nedᵀ;  ∂/∂δp = (C_e^n (I − u uᵀ) w_k / r_k)ᵀ (line of sight)
//          + the turning of C_n^e with position: δN → (1/ρ_N) uᵀ ∂(C_n^e v)/∂L,
//            δE → (1/(ρ_E cos L)) uᵀ ∂(C_n^e v)/∂λ;  ∂/∂d = 1.
// The antenna is taken at the IMU (no lever arm for range rates).
#include <satellite_processor.hpp>

namespace pntfuse::gnss {

class PseudorangeRateProcessor final : public SatelliteProcessor {
 public:
  void configure(const ConfigNode& config) override;
  bool generate_model(const Measurement& measurement, const NavSolution& reference,
                      const Eigen::VectorXd& x_touched, MeasurementModel& model) const override;
  void measurement_function(const NavSolution& reference, const Eigen::VectorXd& x_hat,
                            const Eigen::VectorXd& x, Eigen::VectorXd& h) const override;
  bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                Measurement& out) const override;

 private:
  // ρ̇ for the PRNs of `prns` (rate: prns.count entries, sized by the caller).
  void range_rates(const NavSolution& reference, const Eigen::Vector3d& dp_ned, const Eigen::Vector3d& v_ned,
                   double drift_m_s, const PrnList& prns, Eigen::Ref<Eigen::VectorXd> rate) const;
  NamedState drift_;
};

}  // namespace pntfuse::gnss
