// Along-track / cross-track projection with the full N/E covariance (cross terms included) and
// the σ-combining quantities, on hand-made covariances whose answers are known in closed form.
#include <pntfuse/runtime/covariance_mode.hpp>
#include <pntfuse/runtime/derived_quantities.hpp>
#include <pntfuse/runtime/trajectory.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace pntfuse::runtime {
namespace {

// A stationary truth at constant heading `yaw_deg`.
Trajectory truth_with_heading(double yaw_deg) {
  std::string csv = "t,lat_deg,lon_deg,alt_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg\n";
  for (int t = 0; t <= 4; ++t) csv += std::to_string(t) + ",45,-75,100,0,0,0,0,0," + std::to_string(yaw_deg) + "\n";
  return Trajectory::from_csv_text(csv, "truth.csv");
}

CovarianceResult one_epoch(const Eigen::Matrix4d& P_pos_vel, double yaw_deg) {
  CovarianceResult r;
  r.state_names = {"ins.pos_n", "ins.pos_e", "ins.pos_d", "ins.vel_n", "ins.vel_e", "ins.vel_d", "ins.tilt_d"};
  r.t_s = {2.0};
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(7, 7);
  P.block<2, 2>(0, 0) = P_pos_vel.block<2, 2>(0, 0);
  P.block<2, 2>(3, 3) = P_pos_vel.block<2, 2>(2, 2);
  r.sigma = P.diagonal().cwiseSqrt().transpose();
  r.horizontal = HorizontalCovariance::for_states(r.state_names, 1);
  r.horizontal.record(0, P, truth_with_heading(yaw_deg).at(2.0));
  return r;
}

TEST(DerivedQuantities, AlongAndCrossTrackProjectTheFullCovarianceOnTheHeading) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P.block<2, 2>(0, 0) << 4.0, 1.5, 1.5, 9.0;     // position, m²: σN 2, σE 3, cov 1.5
  P.block<2, 2>(2, 2) << 0.25, -0.1, -0.1, 0.01;  // velocity, (m/s)²

  // Heading east: along = E, cross = −N direction.
  const CovarianceResult east = one_epoch(P, 90.0);
  EXPECT_NEAR(quantity_series(east, "along_track_position")[0], 3.0, 1e-9);
  EXPECT_NEAR(quantity_series(east, "cross_track_position")[0], 2.0, 1e-9);
  // Heading 45°: u = (1, 1)/√2 → (4 + 9 + 2·1.5)/2 = 8; v = (−1, 1)/√2 → (4 + 9 − 3)/2 = 5.
  const CovarianceResult northeast = one_epoch(P, 45.0);
  EXPECT_NEAR(quantity_series(northeast, "along_track_position")[0], std::sqrt(8.0), 1e-9);
  EXPECT_NEAR(quantity_series(northeast, "cross_track_position")[0], std::sqrt(5.0), 1e-9);
  // Heading 135° swaps the sign of the cross term's contribution.
  EXPECT_NEAR(quantity_series(one_epoch(P, 135.0), "along_track_position")[0], std::sqrt(5.0), 1e-9);
  EXPECT_NEAR(quantity_series(northeast, "along_track_velocity")[0], std::sqrt((0.25 + 0.01 - 0.2) / 2), 1e-9);
  EXPECT_NEAR(quantity_series(northeast, "cross_track_velocity")[0], std::sqrt((0.25 + 0.01 + 0.2) / 2), 1e-9);
}

TEST(DerivedQuantities, HorizontalThreeDimensionalAndStateColumns) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P.block<2, 2>(0, 0) << 4.0, 1.5, 1.5, 9.0;
  P.block<2, 2>(2, 2) << 0.25, 0.0, 0.0, 0.01;
  const CovarianceResult r = one_epoch(P, 0.0);
  EXPECT_NEAR(quantity_series(r, "horizontal_position")[0], std::sqrt(13.0), 1e-12);
  EXPECT_NEAR(quantity_series(r, "position_3d")[0], std::sqrt(14.0), 1e-12);  // pos_d σ 1
  EXPECT_NEAR(quantity_series(r, "horizontal_velocity")[0], std::sqrt(0.26), 1e-12);
  EXPECT_NEAR(quantity_series(r, "heading")[0], 1.0, 1e-12);
  EXPECT_NEAR(quantity_series(r, "ins.pos_e")[0], 3.0, 1e-12);
  EXPECT_EQ(quantity_problem(r.state_names, "along_track_position"), "");
  EXPECT_NE(quantity_problem(r.state_names, "horizontal_postion").find("did you mean 'horizontal_position'"),
            std::string::npos);
  EXPECT_NE(quantity_problem({"clock.bias"}, "horizontal_position").find("no state block"), std::string::npos);
}

}  // namespace
}  // namespace pntfuse::runtime
