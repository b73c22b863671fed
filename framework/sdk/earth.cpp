#include <pntfuse/earth.hpp>

#include <cmath>

namespace pntfuse::earth {

double meridian_radius_m(const Latitude& lat) {
  const double d = 1.0 - kEccentricitySq * lat.sin * lat.sin;
  return kSemiMajorAxis_m * (1.0 - kEccentricitySq) / (d * std::sqrt(d));
}
double meridian_radius_m(double lat_rad) { return meridian_radius_m(Latitude(lat_rad)); }

double transverse_radius_m(const Latitude& lat) {
  return kSemiMajorAxis_m / std::sqrt(1.0 - kEccentricitySq * lat.sin * lat.sin);
}
double transverse_radius_m(double lat_rad) { return transverse_radius_m(Latitude(lat_rad)); }

namespace {
// Constants of Groves (2.134) and (2.140)-(2.141), shared by gravity_ned and its partials.
constexpr double kGammaEquator_m_s2 = 9.7803253359;
constexpr double kSomiglianaK = 0.001931853;
constexpr double kGNorthPerMetre = -8.08e-9;  // north component coefficient, 1/s² (times sin 2L)
double m_ratio() {
  return kOmegaIe_rad_s * kOmegaIe_rad_s * kSemiMajorAxis_m * kSemiMajorAxis_m * kSemiMinorAxis_m /
         kGM_m3_s2;
}
}  // namespace

Eigen::Vector3d gravity_ned(const Latitude& lat, double alt_m) {
  // Somigliana surface gravity, Groves (2.134); height dependence, Groves (2.140)-(2.141).
  const double s2 = lat.sin * lat.sin;
  const double g0 = kGammaEquator_m_s2 * (1.0 + kSomiglianaK * s2) / std::sqrt(1.0 - kEccentricitySq * s2);
  const double R0 = kSemiMajorAxis_m;
  const double m = m_ratio();
  const double g_down =
      g0 * (1.0 - 2.0 / R0 * (1.0 + kFlattening * (1.0 - 2.0 * s2) + m) * alt_m +
            3.0 / (R0 * R0) * alt_m * alt_m);
  const double g_north = kGNorthPerMetre * alt_m * std::sin(2.0 * lat.rad);
  return {g_north, 0.0, g_down};
}
Eigen::Vector3d gravity_ned(double lat_rad, double alt_m) { return gravity_ned(Latitude(lat_rad), alt_m); }

GravityPartials gravity_ned_partials(double lat_rad, double alt_m) {
  const double s2 = std::sin(lat_rad) * std::sin(lat_rad);
  const double ds2_dlat = std::sin(2.0 * lat_rad);
  const double D = 1.0 - kEccentricitySq * s2;
  const double g0 = kGammaEquator_m_s2 * (1.0 + kSomiglianaK * s2) / std::sqrt(D);
  const double dg0_ds2 = kGammaEquator_m_s2 * (kSomiglianaK / std::sqrt(D) +
                                               (1.0 + kSomiglianaK * s2) * 0.5 * kEccentricitySq /
                                                   (D * std::sqrt(D)));
  const double R0 = kSemiMajorAxis_m;
  const double m = m_ratio();
  const double height_factor =
      1.0 - 2.0 / R0 * (1.0 + kFlattening * (1.0 - 2.0 * s2) + m) * alt_m +
      3.0 / (R0 * R0) * alt_m * alt_m;
  GravityPartials p;
  p.d_dlat = {kGNorthPerMetre * alt_m * 2.0 * std::cos(2.0 * lat_rad), 0.0,
              dg0_ds2 * ds2_dlat * height_factor +
                  g0 * 4.0 * kFlattening * alt_m / R0 * ds2_dlat};
  p.d_dalt = {kGNorthPerMetre * std::sin(2.0 * lat_rad), 0.0,
              g0 * (-2.0 / R0 * (1.0 + kFlattening * (1.0 - 2.0 * s2) + m) +
                    6.0 * alt_m / (R0 * R0))};
  return p;
}

Eigen::Vector3d omega_ie_n(const Latitude& lat) {
  return {kOmegaIe_rad_s * lat.cos, 0.0, -kOmegaIe_rad_s * lat.sin};
}
Eigen::Vector3d omega_ie_n(double lat_rad) { return omega_ie_n(Latitude(lat_rad)); }

Eigen::Vector3d omega_en_n(const Latitude& lat, double alt_m, const Eigen::Vector3d& v_ned) {
  const double RN = meridian_radius_m(lat) + alt_m;
  const double RE = transverse_radius_m(lat) + alt_m;
  return {v_ned.y() / RE, -v_ned.x() / RN, -v_ned.y() * std::tan(lat.rad) / RE};
}
Eigen::Vector3d omega_en_n(double lat_rad, double alt_m, const Eigen::Vector3d& v_ned) {
  return omega_en_n(Latitude(lat_rad), alt_m, v_ned);
}

Eigen::Vector3d ned_offset_m(double lat_a_rad, double lon_a_rad, double alt_a_m, double lat_b_rad,
                             double lon_b_rad, double alt_b_m) {
  const double RN = meridian_radius_m(lat_a_rad) + alt_a_m;
  const double RE = transverse_radius_m(lat_a_rad) + alt_a_m;
  return {(lat_b_rad - lat_a_rad) * RN,
          std::remainder(lon_b_rad - lon_a_rad, 2.0 * M_PI) * RE * std::cos(lat_a_rad),
          -(alt_b_m - alt_a_m)};
}

Geodetic offset_position(const NavSolution& origin, const Eigen::Vector3d& d_ned_m) {
  const double RN = meridian_radius_m(origin.lat_rad) + origin.alt_m;
  const double RE = transverse_radius_m(origin.lat_rad) + origin.alt_m;
  return {origin.lat_rad + d_ned_m.x() / RN,
          origin.lon_rad + d_ned_m.y() / (RE * std::cos(origin.lat_rad)),
          origin.alt_m - d_ned_m.z()};
}

}  // namespace pntfuse::earth
