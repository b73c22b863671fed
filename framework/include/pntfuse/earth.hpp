#pragma once
// WGS-84 Earth model (Groves, "Principles of GNSS, Inertial, and Multisensor Integrated
// Navigation Systems", 2nd ed., §2.4 and §2.4.7).
#include <pntfuse/export.hpp>
#include <pntfuse/types.hpp>

#include <Eigen/Core>

#include <cmath>
#include <Eigen/Geometry>

namespace pntfuse::earth {

inline constexpr double kSemiMajorAxis_m = 6378137.0;
inline constexpr double kFlattening = 1.0 / 298.257223563;
inline constexpr double kEccentricitySq = kFlattening * (2.0 - kFlattening);
inline constexpr double kSemiMinorAxis_m = kSemiMajorAxis_m * (1.0 - kFlattening);
inline constexpr double kOmegaIe_rad_s = 7.292115e-5;  // Earth rotation rate
inline constexpr double kGM_m3_s2 = 3.986004418e14;

// A geodetic latitude with its sine and cosine, for code that needs several of the quantities
// below at one latitude (a strapdown step): one sin/cos pair instead of one per quantity. The
// overloads taking it give bit for bit the results of those taking lat_rad.
struct Latitude {
  explicit Latitude(double lat_rad) : rad(lat_rad), sin(std::sin(lat_rad)), cos(std::cos(lat_rad)) {}
  double rad, sin, cos;
};

// Meridian (north-south) radius of curvature R_N, Groves (2.105).
PNTFUSE_SDK_API double meridian_radius_m(double lat_rad);
PNTFUSE_SDK_API double meridian_radius_m(const Latitude& lat);
// Transverse (east-west) radius of curvature R_E, Groves (2.106).
PNTFUSE_SDK_API double transverse_radius_m(double lat_rad);
PNTFUSE_SDK_API double transverse_radius_m(const Latitude& lat);
// Gravity (gravitation + centrifugal) in NED, Somigliana on the ellipsoid with the height
// correction of Groves (2.134)/(2.135).
PNTFUSE_SDK_API Eigen::Vector3d gravity_ned(double lat_rad, double alt_m);
PNTFUSE_SDK_API Eigen::Vector3d gravity_ned(const Latitude& lat, double alt_m);
// Analytic partial derivatives of gravity_ned (for linearized error models).
struct GravityPartials {
  Eigen::Vector3d d_dlat;  // ∂g/∂lat, m/s² per rad
  Eigen::Vector3d d_dalt;  // ∂g/∂alt, 1/s²
};
PNTFUSE_SDK_API GravityPartials gravity_ned_partials(double lat_rad, double alt_m);
// Earth rate in NED, rad/s.
PNTFUSE_SDK_API Eigen::Vector3d omega_ie_n(double lat_rad);
PNTFUSE_SDK_API Eigen::Vector3d omega_ie_n(const Latitude& lat);
// Transport rate in NED, rad/s, Groves (5.44).
PNTFUSE_SDK_API Eigen::Vector3d omega_en_n(double lat_rad, double alt_m, const Eigen::Vector3d& v_ned);
PNTFUSE_SDK_API Eigen::Vector3d omega_en_n(const Latitude& lat, double alt_m, const Eigen::Vector3d& v_ned);
// Small geodetic offset (b − a) expressed in metres N, E, D at a (exact to first order in the offset).
PNTFUSE_SDK_API Eigen::Vector3d ned_offset_m(double lat_a_rad, double lon_a_rad, double alt_a_m,
                                             double lat_b_rad, double lon_b_rad, double alt_b_m);

struct Geodetic {
  double lat_rad = 0.0, lon_rad = 0.0, alt_m = 0.0;
};
// The point at NED offset d_ned (m) from `origin` in the local chart of ned_offset_m (its exact
// inverse: radii of curvature at the origin).
PNTFUSE_SDK_API Geodetic offset_position(const NavSolution& origin, const Eigen::Vector3d& d_ned_m);

}  // namespace pntfuse::earth
