#include "gnss_pseudorange_rate.hpp"

#include <pntfuse/earth.hpp>

#include <cmath>

namespace pntfuse::gnss {

void PseudorangeRateProcessor::configure(const ConfigNode& config) {
  configure_common(config, "sigma", kPosition | kVelocity);
  drift_ = resolve_named_block(config, "clock_block", context(), "clock_drift");
}

void PseudorangeRateProcessor::range_rates(const NavSolution& reference, const Eigen::Vector3d& dp_ned,
                                           const Eigen::Vector3d& v_ned, double drift_m_s, const PrnList& prns,
                                           Eigen::Ref<Eigen::VectorXd> rate) const {
  const earth::Geodetic a = earth::offset_position(reference, dp_ned);
  const Eigen::Vector3d r_a = ecef_position(a.lat_rad, a.lon_rad, a.alt_m);
  const Eigen::Vector3d v_a = ned_to_ecef(a.lat_rad, a.lon_rad) * v_ned;
  for (int i = 0; i < prns.count; ++i) {
    const SatelliteState s = constellation_.satellite_by_prn(prns.prn[static_cast<std::size_t>(i)], reference.t_s);
    rate(i) = (s.r_ecef - r_a).normalized().dot(s.v_ecef - v_a) + drift_m_s;
  }
}

bool PseudorangeRateProcessor::generate_model(const Measurement& measurement, const NavSolution& reference,
                                              const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  const PrnList prns = model_prns(measurement, reference);
  if (prns.count == 0) return false;
  const Eigen::Index m = prns.count;
  const earth::Geodetic a = earth::offset_position(reference, -gather(x_touched, ins_.pos));
  const Eigen::Vector3d v_ned = reference.v_ned - gather(x_touched, ins_.vel);
  const Eigen::Vector3d r_a = ecef_position(a.lat_rad, a.lon_rad, a.alt_m);
  const Eigen::Matrix3d C_n_e = ned_to_ecef(a.lat_rad, a.lon_rad);
  const Eigen::Vector3d v_a = C_n_e * v_ned;
  // ∂(C_n^e v)/∂L and ∂/∂λ from the derivatives of the NED axes (n, e, d the columns of C_n^e):
  // ∂n/∂L = d, ∂e/∂L = 0, ∂d/∂L = −n; ∂n/∂λ = −sin L e, ∂e/∂λ = sin L n + cos L d, ∂d/∂λ = −cos L e.
  const Eigen::Vector3d n = C_n_e.col(0), e = C_n_e.col(1), d = C_n_e.col(2);
  const double sL = std::sin(a.lat_rad), cL = std::cos(a.lat_rad);
  const Eigen::Vector3d dv_dL = v_ned.x() * d - v_ned.z() * n;
  const Eigen::Vector3d dv_dlon = -v_ned.x() * sL * e + v_ned.y() * (sL * n + cL * d) - v_ned.z() * cL * e;
  const double rho_N = earth::meridian_radius_m(reference.lat_rad) + reference.alt_m;
  const double rho_E_cos = (earth::transverse_radius_m(reference.lat_rad) + reference.alt_m) * std::cos(reference.lat_rad);
  model.H.setZero(m, ins_.size + clock_.block_size);
  for (Eigen::Index i = 0; i < m; ++i) {
    const SatelliteState s = constellation_.satellite_by_prn(prns.prn[static_cast<std::size_t>(i)], reference.t_s);
    const LineOfSight los = line_of_sight(s, r_a, C_n_e);
    const Eigen::Vector3d w = s.v_ecef - v_a;
    Eigen::Vector3d d_pos = C_n_e.transpose() * ((w - los.u_ecef * los.u_ecef.dot(w)) / los.range_m);
    d_pos.x() += los.u_ecef.dot(dv_dL) / rho_N;
    d_pos.y() += los.u_ecef.dot(dv_dlon) / rho_E_cos;
    scatter_columns(model.H, static_cast<int>(i), ins_.pos, d_pos.transpose());
    scatter_columns(model.H, static_cast<int>(i), ins_.vel, los.u_ned.transpose());
    model.H(i, clock_column(drift_.index)) = 1.0;
  }
  return complete_model(measurement, reference, x_touched, model);
}

void PseudorangeRateProcessor::measurement_function(const NavSolution& reference, const Eigen::VectorXd&,
                                                    const Eigen::VectorXd& x, Eigen::VectorXd& h) const {
  const PrnList prns = model_prns(Measurement{}, reference);
  h.resize(prns.count);
  range_rates(reference, -gather(x, ins_.pos), reference.v_ned - gather(x, ins_.vel), x(clock_column(drift_.index)),
              prns, h);
}

bool PseudorangeRateProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                                        Measurement& out) const {
  const double drift = true_touched(clock_column(drift_.index));
  Eigen::Matrix<double, 1, 1> rate;  // fixed size: simulate() runs every epoch
  return simulate_rows(truth, rng, out, [&](int prn) {
    range_rates(truth, Eigen::Vector3d::Zero(), truth.v_ned, drift, single(prn), rate);
    return rate(0);
  });
}

}  // namespace pntfuse::gnss
