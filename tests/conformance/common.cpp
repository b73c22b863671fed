#include "common.hpp"

#include <pntfuse/rotation.hpp>

namespace conformance {

std::vector<pntfuse::NavSolution> flight_points() {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  pntfuse::NavSolution a;
  a.t_s = 100.0;
  a.lat_rad = 39.8 * kDeg;
  a.lon_rad = -84.0 * kDeg;
  a.alt_m = 500.0;
  a.v_ned = Eigen::Vector3d(70.7, 70.7, -1.0);
  a.C_b_n = pntfuse::dcm_from_euler(0.3, 0.05, 0.8);
  a.f_ned = Eigen::Vector3d(1.2, -2.5, -9.9);
  a.omega_ib_b = Eigen::Vector3d(0.01, -0.02, 0.08);
  pntfuse::NavSolution b = a;
  b.t_s = 250.0;
  b.lat_rad = -60.0 * kDeg;
  b.lon_rad = 150.0 * kDeg;
  b.alt_m = 9000.0;
  b.v_ned = Eigen::Vector3d(-150.0, 40.0, 3.0);
  b.C_b_n = pntfuse::dcm_from_euler(-0.4, -0.1, 2.9);
  b.f_ned = Eigen::Vector3d(-0.3, 0.8, -9.7);
  b.omega_ib_b = Eigen::Vector3d(-0.03, 0.01, -0.05);
  return {a, b};
}

}  // namespace conformance
