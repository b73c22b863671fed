#include "mechanization.hpp"

#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>

#include <cmath>

namespace pntfuse::runtime::detail {

IntervalTerms interval_terms(const NavSolution& start, const MechanizationHistory& history,
                             double dt_s) {
  double lat_rad = start.lat_rad;
  double alt_m = start.alt_m;
  Eigen::Vector3d v_ned = start.v_ned;
  if (history.valid) {
    const double half = 0.5 * dt_s;
    lat_rad += half * history.lat_rad_s;
    alt_m += half * history.alt_m_s;
    v_ned += half * history.v_ned_dot;
  }
  const earth::Latitude lat(lat_rad);
  const Eigen::Vector3d w_ie = earth::omega_ie_n(lat);
  const Eigen::Vector3d w_en = earth::omega_en_n(lat, alt_m, v_ned);
  IntervalTerms terms;
  terms.zeta_n = (w_ie + w_en) * dt_s;
  terms.dv_gravity_coriolis_n = (earth::gravity_ned(lat, alt_m) - (2.0 * w_ie + w_en).cross(v_ned)) * dt_s;
  return terms;
}

Eigen::Vector3d coning_rotation(const ImuIncrement& inc, const MechanizationHistory& history) {
  if (!history.valid) return inc.dtheta_b;
  return inc.dtheta_b + history.previous.dtheta_b.cross(inc.dtheta_b) / 12.0;
}

Eigen::Vector3d sculling_corrected(const ImuIncrement& inc, const MechanizationHistory& history) {
  if (!history.valid) return inc.dv_b;
  return inc.dv_b + (history.previous.dtheta_b.cross(inc.dv_b) +
                     history.previous.dv_b.cross(inc.dtheta_b)) / 12.0;
}

Eigen::Matrix3d correction_matrix(const MechanizationHistory& history) {
  if (!history.valid) return Eigen::Matrix3d::Identity();
  return Eigen::Matrix3d::Identity() + skew(history.previous.dtheta_b) / 12.0;
}

namespace {
// Coefficients of the rotation-vector series for θ = |α|: sin θ/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³.
// Taylor series below θ = 0.1 (truncation < 3e-15 relative): no trigonometry for the typical
// per-interval rotation and no cancellation as θ → 0.
struct RotationCoefficients {
  double sinc, a1, a2;
};

RotationCoefficients rotation_coefficients(double theta_sq) {
  RotationCoefficients c{};
  if (theta_sq < 1e-2) {
    const double t2 = theta_sq, t4 = t2 * t2, t6 = t4 * t2;
    c.a1 = 0.5 - t2 / 24.0 + t4 / 720.0 - t6 / 40320.0;
    c.a2 = 1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0 - t6 / 362880.0;
    c.sinc = 1.0 - t2 * c.a2;
    return c;
  }
  const double theta = std::sqrt(theta_sq);
  c.sinc = std::sin(theta) / theta;
  c.a1 = (1.0 - std::cos(theta)) / theta_sq;
  c.a2 = (1.0 - c.sinc) / theta_sq;
  return c;
}
}  // namespace

Eigen::Vector3d specific_force_increment_ned(const Eigen::Matrix3d& C_b_n, const Eigen::Vector3d& alpha,
                                             const Eigen::Vector3d& zeta_n, const Eigen::Vector3d& u) {
  const RotationCoefficients c = rotation_coefficients(alpha.squaredNorm());
  const Eigen::Vector3d alpha_x_u = alpha.cross(u);
  const Eigen::Vector3d body = u + c.a1 * alpha_x_u + c.a2 * alpha.cross(alpha_x_u);
  const Eigen::Vector3d Cu = C_b_n * u;
  const Eigen::Vector3d nav_terms =
      -0.5 * Cu - (C_b_n * alpha_x_u) / 3.0 + zeta_n.cross(Cu) / 6.0;
  return C_b_n * body + zeta_n.cross(nav_terms);
}

Eigen::Matrix3d nav_frame_rotation(const Eigen::Vector3d& zeta_n) {
  const Eigen::Matrix3d Z = skew(zeta_n);
  return Eigen::Matrix3d::Identity() - Z + 0.5 * Z * Z;
}

Eigen::Matrix3d update_attitude(const Eigen::Matrix3d& C_b_n, const Eigen::Vector3d& alpha,
                                const Eigen::Vector3d& zeta_n) {
  // e^{[α×]} = I + sinc [α×] + a1 [α×]² (Rodrigues) with the coefficients shared with A(α).
  const RotationCoefficients c = rotation_coefficients(alpha.squaredNorm());
  const Eigen::Matrix3d K = skew(alpha);
  const Eigen::Matrix3d body_rotation = Eigen::Matrix3d::Identity() + c.sinc * K + c.a1 * K * K;
  const Eigen::Matrix3d C = nav_frame_rotation(zeta_n) * (C_b_n * body_rotation);
  // One Newton step towards the nearest orthonormal matrix, C (3I − CᵀC)/2: removes the
  // rounding drift each step at a fraction of the SVD cost of pntfuse::orthonormalize.
  return 0.5 * C * (3.0 * Eigen::Matrix3d::Identity() - C.transpose() * C);
}

void update_position(const NavSolution& before, NavSolution& after, double dt_s) {
  const double half = 0.5 * dt_s;
  after.alt_m = before.alt_m - half * (before.v_ned.z() + after.v_ned.z());
  const earth::Latitude lat_before(before.lat_rad);
  const double RN = earth::meridian_radius_m(lat_before);
  const double RE_before = earth::transverse_radius_m(lat_before);
  after.lat_rad = before.lat_rad + half * (before.v_ned.x() / (RN + before.alt_m) +
                                           after.v_ned.x() / (RN + after.alt_m));
  const earth::Latitude lat_after(after.lat_rad);
  const double RE_after = earth::transverse_radius_m(lat_after);
  after.lon_rad = before.lon_rad + half * (before.v_ned.y() / ((RE_before + before.alt_m) * lat_before.cos) +
                                           after.v_ned.y() / ((RE_after + after.alt_m) * lat_after.cos));
}

void record_history(MechanizationHistory& history, const NavSolution& before,
                    const NavSolution& after, const ImuIncrement& inc, double dt_s) {
  history.valid = true;
  history.previous = inc;
  history.lat_rad_s = (after.lat_rad - before.lat_rad) / dt_s;
  history.alt_m_s = (after.alt_m - before.alt_m) / dt_s;
  history.v_ned_dot = (after.v_ned - before.v_ned) / dt_s;
}

}  // namespace pntfuse::runtime::detail
