// trajgen: the shipped figure-eight is kinematically consistent (velocity integrates to position,
// attitude matches the motion, specific force continuous within the ramp-derived jerk bound),
// the committed CSV is what its profile generates, the Ottawa survey stays on the map, and
// profile errors carry file:line:col.
#include <pntfuse/config.hpp>
#include <pntfuse/internal/config_node.hpp>
#include <pntfuse/earth.hpp>
#include <pntfuse/runtime/motion_profile.hpp>
#include <pntfuse/runtime/trajectory.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <fstream>

#include <sys/wait.h>
#include <unistd.h>

using pntfuse::runtime::Maneuver;
using pntfuse::runtime::MotionProfile;
using pntfuse::runtime::Trajectory;
using pntfuse::runtime::TrajectorySample;
namespace earth = pntfuse::earth;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = PNTFUSE_SOURCE_DIR;
const fs::path kFigure8 = kSource / "data/figure8_truth.csv";

MotionProfile figure8_profile() {
  return pntfuse::runtime::parse_motion_profile(pntfuse::load_config_file(kSource / "data/profiles/figure8.yaml"));
}

// Largest |d f/dt| the profile's ramps allow (quintic ramp: max r' = 15/8, max r'' = 10/√3):
//   turn:       V (ψ̇_c r'/T_r) + V ψ̇_c²    (turn-rate build-up + rotation of the centripetal term)
//   climb:      V (γ_c r''/T_r²) + V (γ_c r'/T_r)²
//   accelerate: a_c r'/T_r
double max_jerk(const MotionProfile& p) {
  const double r1 = 15.0 / 8.0, r2 = 10.0 / std::sqrt(3.0);
  double J = 0.0, t0 = 0.0;
  for (const Maneuver& m : p.maneuvers) {
    const double V = pntfuse::runtime::motion_state(p, t0 + 0.5 * m.duration_s).speed_m_s;
    const double c = std::abs(m.peak);
    switch (m.kind) {
      case Maneuver::Kind::turn: J = std::max(J, V * c * r1 / m.ramp_s + V * c * c); break;
      case Maneuver::Kind::climb:
        J = std::max(J, V * c * r2 / (m.ramp_s * m.ramp_s) + V * std::pow(c * r1 / m.ramp_s, 2));
        break;
      case Maneuver::Kind::accelerate: J = std::max(J, c * r1 / m.ramp_s); break;
      case Maneuver::Kind::straight: break;
    }
    t0 += m.duration_s;
  }
  return J;
}

double heading(const TrajectorySample& s) { return std::atan2(s.v_ned.y(), s.v_ned.x()); }
double horizontal_speed(const TrajectorySample& s) { return s.v_ned.head<2>().norm(); }

}  // namespace

TEST(Trajgen, CommittedFigureEightIsWhatItsProfileGenerates) {
  if (!fs::exists(kFigure8)) GTEST_SKIP() << kFigure8 << " missing";
  const auto generated = pntfuse::runtime::generate_trajectory(figure8_profile());
  const Trajectory traj = Trajectory::load_csv(kFigure8);
  const auto& committed = traj.samples();
  ASSERT_EQ(generated.size(), committed.size());
  const double deg = M_PI / 180.0;
  for (std::size_t i = 0; i < committed.size(); ++i) {
    const auto &g = generated[i], &c = committed[i];
    ASSERT_NEAR(g.t_s, c.t_s, 1e-12);
    ASSERT_NEAR(g.lat_rad, c.lat_rad, 6e-11 * deg) << i;
    ASSERT_NEAR(g.lon_rad, c.lon_rad, 6e-11 * deg) << i;
    ASSERT_NEAR(g.alt_m, c.alt_m, 6e-6) << i;
    ASSERT_LT((g.v_ned - c.v_ned).cwiseAbs().maxCoeff(), 6e-7) << i;
    ASSERT_LT((g.rpy_rad - c.rpy_rad).cwiseAbs().maxCoeff(), 6e-10 * deg) << i;
  }
  EXPECT_NEAR(committed.back().t_s, 407.6, 1e-9);
}

// Δp over each 0.1 s step vs the trapezoid of v_ned: the difference is bounded by
// h³/12·max|v̈| (trapezoid rule, v̈ ≤ the ramp jerk bound) plus the CSV rounding
// (1e-12° on lat/lon, 1e-6 m on alt). Measured: 1.06e-4 m (bound 1.82e-4 m).
TEST(Trajgen, FigureEightVelocityIntegratesToPosition) {
  if (!fs::exists(kFigure8)) GTEST_SKIP() << kFigure8 << " missing";
  const Trajectory traj = Trajectory::load_csv(kFigure8);
  const auto& s = traj.samples();
  const double h = 0.1;
  const double bound = std::pow(h, 3) / 12.0 * max_jerk(figure8_profile()) + 2.2e-5;
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    const double lat = 0.5 * (s[k].lat_rad + s[k + 1].lat_rad), alt = 0.5 * (s[k].alt_m + s[k + 1].alt_m);
    const Eigen::Vector3d dp((s[k + 1].lat_rad - s[k].lat_rad) * (earth::meridian_radius_m(lat) + alt),
                             (s[k + 1].lon_rad - s[k].lon_rad) * (earth::transverse_radius_m(lat) + alt) * std::cos(lat),
                             -(s[k + 1].alt_m - s[k].alt_m));
    worst = std::max(worst, (dp - 0.5 * h * (s[k].v_ned + s[k + 1].v_ned)).cwiseAbs().maxCoeff());
  }
  std::printf("  figure-eight: max |dp - trapezoid(v)| = %.2e m (bound %.2e m)\n", worst, bound);
  EXPECT_LT(worst, bound);
}

// yaw = heading of v, pitch = flight-path angle atan2(−v_D, |v_H|) (to the CSV rounding,
// 1e-8 rad), roll = atan(|v_H| ψ̇ / g) with ψ̇ from a central difference of the heading, whose
// error h²/6·max|ψ'''| (ψ''' ≤ ψ̇_c·(10/√3)/T_r²) bounds the roll check. Measured: yaw/pitch
// 8e-11 rad, roll 1.8e-4 rad (bound 2.0e-4 rad); peak bank 25.000°, peak pitch 2.87°/−3.00°.
TEST(Trajgen, FigureEightAttitudeIsConsistentWithTheMotion) {
  if (!fs::exists(kFigure8)) GTEST_SKIP() << kFigure8 << " missing";
  const Trajectory traj = Trajectory::load_csv(kFigure8);
  const auto& s = traj.samples();
  const MotionProfile p = figure8_profile();
  double psi3 = 0.0;
  for (const Maneuver& m : p.maneuvers)
    if (m.kind == Maneuver::Kind::turn) psi3 = std::max(psi3, std::abs(m.peak) * 10.0 / std::sqrt(3.0) / (m.ramp_s * m.ramp_s));
  const double h = 0.1, V = 110.0, g = 9.80;
  const double roll_bound = V / g * h * h / 6.0 * psi3 + 2e-6;  // + margin for the CSV rounding
  double e_yaw = 0, e_pitch = 0, e_roll = 0, max_roll = 0, max_pitch = 0, min_pitch = 0;
  for (std::size_t k = 1; k + 1 < s.size(); ++k) {
    e_yaw = std::max(e_yaw, std::abs(std::remainder(s[k].rpy_rad.z() - heading(s[k]), 2 * M_PI)));
    e_pitch = std::max(e_pitch, std::abs(s[k].rpy_rad.y() - std::atan2(-s[k].v_ned.z(), horizontal_speed(s[k]))));
    const double psi_dot = std::remainder(heading(s[k + 1]) - heading(s[k - 1]), 2 * M_PI) / (2 * h);
    const double gk = earth::gravity_ned(s[k].lat_rad, s[k].alt_m).z();
    e_roll = std::max(e_roll, std::abs(s[k].rpy_rad.x() - std::atan(horizontal_speed(s[k]) * psi_dot / gk)));
    max_roll = std::max(max_roll, std::abs(s[k].rpy_rad.x()));
    max_pitch = std::max(max_pitch, s[k].rpy_rad.y());
    min_pitch = std::min(min_pitch, s[k].rpy_rad.y());
  }
  const double deg = 180.0 / M_PI;
  std::printf("  figure-eight attitude: yaw %.1e, pitch %.1e, roll %.1e rad (bound %.1e); peak bank %.3f deg, "
              "pitch %.2f/%.2f deg\n", e_yaw, e_pitch, e_roll, roll_bound, max_roll * deg, max_pitch * deg, min_pitch * deg);
  EXPECT_LT(e_yaw, 2e-8);
  EXPECT_LT(e_pitch, 2e-8);
  EXPECT_LT(e_roll, roll_bound);
  EXPECT_NEAR(max_roll * deg, 25.0, 1e-3);  // bank_deg: 25 in the profile
  EXPECT_NEAR(max_pitch * deg, std::asin(5.0 / 100.0) * deg, 1e-6);  // climb at 5 m/s, 100 m/s
  EXPECT_NEAR(min_pitch * deg, -3.0, 1e-6);                          // descent at 3°
}

// f_ned from Trajectory::at() at 50 Hz never changes faster than the ramps allow: no jumps.
// A turn entered without a ramp would jump by V ψ̇ = 4.6 m/s². Measured max |df/dt| 1.72 m/s³
// (bound 1.92 m/s³ from the ramps, ×1.05 + 0.01 for the interpolation).
TEST(Trajgen, FigureEightSpecificForceIsContinuous) {
  if (!fs::exists(kFigure8)) GTEST_SKIP() << kFigure8 << " missing";
  const Trajectory traj = Trajectory::load_csv(kFigure8);
  const double J = max_jerk(figure8_profile());
  const double dt = 0.02;
  double worst = 0.0;
  Eigen::Vector3d f_prev = traj.at(traj.start_time_s()).f_ned;
  for (double t = traj.start_time_s() + dt; t <= traj.end_time_s(); t += dt) {
    const Eigen::Vector3d f = traj.at(t).f_ned;
    worst = std::max(worst, (f - f_prev).norm() / dt);
    f_prev = f;
  }
  std::printf("  figure-eight: max |df/dt| %.3f m/s^3 (ramp bound %.3f m/s^3)\n", worst, J);
  EXPECT_LT(worst, 1.05 * J + 0.01);
  EXPECT_GT(worst, 0.5 * J);  // the bound is not vacuous
}

// The generated 3 h survey (build target truth_data) stays inside the anomaly map's
// 44.75–45.85°N, 76.45–74.95°W with the asked margins (±0.45° lat, ±0.65° lon of 45.3°N 75.7°W).
TEST(Trajgen, OttawaSurveyStaysOverTheMap) {
  const fs::path file = fs::path(PNTFUSE_GENERATED_DATA_DIR) / "ottawa_truth.csv";
  if (!fs::exists(file)) GTEST_SKIP() << file << " not generated (build target truth_data)";
  const Trajectory traj = Trajectory::load_csv(file);
  const auto& s = traj.samples();
  ASSERT_EQ(s.size(), 10801u);
  EXPECT_DOUBLE_EQ(s.back().t_s, 10800.0);
  for (const auto& x : s) {
    ASSERT_LT(std::abs(x.lat_rad * 180 / M_PI - 45.3), 0.45);
    ASSERT_LT(std::abs(x.lon_rad * 180 / M_PI + 75.7), 0.65);
    ASSERT_NEAR(x.alt_m, 400.0, 1e-6);
    ASSERT_NEAR(x.v_ned.norm(), 80.0, 1e-5);
  }
}

namespace {

std::string profile_error(const std::string& yaml) {
  try {
    pntfuse::runtime::parse_motion_profile(pntfuse::parse_config(yaml, "p.yaml"));
  } catch (const pntfuse::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string kStart = "start: {lat_deg: 45, lon_deg: -75, alt: 400, heading_deg: 0, speed: 100}\n";

}  // namespace

TEST(Trajgen, ProfileErrorsNameLineColumnAndKey) {
  EXPECT_EQ(profile_error(kStart + "segments:\n  - {type: straight, duration: 10, banks: 3}\n"),
            "p.yaml:3:36: segments[0].banks: unknown key; expected one of: duration, type");
  EXPECT_EQ(profile_error(kStart + "segments:\n  - {type: turn, heading_change_deg: 90, bank_deg: 20, turn_rate_deg_s: 3}\n"),
            "p.yaml:3:56: segments[0].turn_rate_deg_s: give exactly one of 'bank_deg' or 'turn_rate_deg_s'");
  EXPECT_EQ(profile_error(kStart + "segments:\n  - {type: turn, heading_change_deg: 5, turn_rate_deg_s: 3}\n"),
            "p.yaml:3:18: segments[0].heading_change_deg: too small for the two 5 s ramps of this "
            "segment (shorten 'ramp' or increase the change)");
  EXPECT_EQ(profile_error(kStart + "segments:\n  - {type: loop, duration: 3}\n"),
            "p.yaml:3:6: segments[0].type: unknown segment type 'loop'; expected straight, turn, climb, descent or accelerate");
  EXPECT_EQ(profile_error(kStart + "segments:\n  - {type: accelerate, speed_change: -120, acceleration: 1}\n"),
            "p.yaml:3:24: segments[0].speed_change: the speed must stay positive");
  EXPECT_EQ(profile_error("segments: []\n" + kStart), "p.yaml:1:11: segments: expected a non-empty list of segments");
  EXPECT_EQ(profile_error(kStart + "segments:\n  - {type: climb, altitude_change: 100}\n"),
            "p.yaml:3:5: segments[0].vertical_speed: give exactly one of 'vertical_speed' or 'flight_path_deg'");
}

// The command line: a bad profile is exit code 2 with a one-line "error:" naming file and line.
TEST(Trajgen, CommandLineReportsBadInputWithExitCode2) {
  const fs::path dir = fs::temp_directory_path() / ("pntfuse_trajgen_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "bad.yaml") << kStart << "segments:\n  - {type: straight, duration: -1}\n";
  const std::string cmd = std::string("\"") + PNTFUSE_TRAJGEN + "\" \"" + (dir / "bad.yaml").string() + "\" -o \"" +
                          (dir / "out.csv").string() + "\" 2> \"" + (dir / "err.txt").string() + "\"";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream err(dir / "err.txt");
  std::string line;
  std::getline(err, line);
  EXPECT_EQ(line, "error: " + (dir / "bad.yaml").string() + ":3:22: segments[0].duration: expected a positive number, got -1");
  EXPECT_FALSE(fs::exists(dir / "out.csv"));
  fs::remove_all(dir);
}
