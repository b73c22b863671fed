#include "gnss_pseudorange.hpp"

#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>

namespace pntfuse::gnss {

void PseudorangeProcessor::configure(const ConfigNode& config) {
  lever_arm_b_m_ = optional_vector3(config, "lever_arm_b");
  configure_common(config, "sigma", kPosition | (lever_arm_b_m_.isZero() ? 0u : kTilt));
}

void PseudorangeProcessor::ranges(const NavSolution& reference, const Eigen::Vector3d& d_ned, double bias_m,
                                  double t_s, const PrnList& prns, Eigen::Ref<Eigen::VectorXd> rho) const {
  const earth::Geodetic a = earth::offset_position(reference, d_ned);
  const Eigen::Vector3d r_a = ecef_position(a.lat_rad, a.lon_rad, a.alt_m);
  for (int i = 0; i < prns.count; ++i)
    rho(i) = (constellation_.satellite_by_prn(prns.prn[static_cast<std::size_t>(i)], t_s).r_ecef - r_a).norm() + bias_m;
}

bool PseudorangeProcessor::generate_model(const Measurement& measurement, const NavSolution& reference,
                                          const Eigen::VectorXd& x_touched, MeasurementModel& model) const {
  const PrnList prns = model_prns(measurement, reference);
  if (prns.count == 0) return false;
  const Eigen::Index m = prns.count;
  const Eigen::Vector3d psi = gather(x_touched, ins_.tilt);
  const Eigen::Vector3d d = -gather(x_touched, ins_.pos) + exp_so3(psi) * (reference.C_b_n * lever_arm_b_m_);
  const earth::Geodetic a = earth::offset_position(reference, d);
  const Eigen::Vector3d r_a = ecef_position(a.lat_rad, a.lon_rad, a.alt_m);
  const Eigen::Matrix3d C_n_e = ned_to_ecef(reference.lat_rad, reference.lon_rad);
  const Eigen::Matrix3d dd_dpsi = d_rotate_d_psi(psi, reference.C_b_n * lever_arm_b_m_);
  model.H.setZero(m, ins_.size + clock_.block_size);
  for (Eigen::Index i = 0; i < m; ++i) {
    const LineOfSight los =
        line_of_sight(constellation_.satellite_by_prn(prns.prn[static_cast<std::size_t>(i)], reference.t_s), r_a, C_n_e);
    scatter_columns(model.H, static_cast<int>(i), ins_.pos, los.u_ned.transpose());
    scatter_columns(model.H, static_cast<int>(i), ins_.tilt, -los.u_ned.transpose() * dd_dpsi);
    model.H(i, clock_column(clock_.index)) = 1.0;
  }
  return complete_model(measurement, reference, x_touched, model);
}

// The rows of generate_model(): the satellites visible from the reference at its time.
void PseudorangeProcessor::measurement_function(const NavSolution& reference, const Eigen::VectorXd&,
                                                const Eigen::VectorXd& x, Eigen::VectorXd& h) const {
  const PrnList prns = model_prns(Measurement{}, reference);
  const Eigen::Vector3d d = -gather(x, ins_.pos) + exp_so3(gather(x, ins_.tilt)) * (reference.C_b_n * lever_arm_b_m_);
  h.resize(prns.count);
  ranges(reference, d, x(clock_column(clock_.index)), reference.t_s, prns, h);
}

bool PseudorangeProcessor::simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                                    Measurement& out) const {
  const Eigen::Vector3d d = truth.C_b_n * lever_arm_b_m_;
  const double bias = true_touched(clock_column(clock_.index));
  Eigen::Matrix<double, 1, 1> rho;  // fixed size: simulate() runs every epoch
  return simulate_rows(truth, rng, out, [&](int prn) {
    ranges(truth, d, bias, truth.t_s, single(prn), rho);
    return rho(0);
  });
}

}  // namespace pntfuse::gnss
