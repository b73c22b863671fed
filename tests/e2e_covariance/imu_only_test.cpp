// Figure-eight, IMU alone (thesis ch. III baseline): the horizontal position σ at 390 s against
// the Schuler-loop closed forms of schuler_model.hpp.
#include "schuler_model.hpp"
#include "support.hpp"

#include <pntfuse/rotation.hpp>

#include <cmath>

namespace pntfuse::e2e {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerHour = kPi / 180.0 / 3600.0;         // rad/s
constexpr double kDegPerRootHour = kPi / 180.0 / 60.0;       // rad/√s
constexpr double kG0 = 9.80665;
constexpr double kT_s = 390.0;

// Initial σ of both figure-eight IMU-only configs, IMU figures of the presets
// (docs/models/pinson15.md "Presets": public Honeywell data; HG9900 VRW is Groves' 20 µg/√Hz
// navigation-grade class figure).
ImuSigmas with_config_initial(ImuSigmas imu) {
  imu.velocity0_mps = 3.0e-4;
  imu.tilt0_rad = 2.0e-4;
  imu.accel_bias0_mps2 = 2.0e-4;
  imu.gyro_bias0_radps = 1.45e-8;
  return imu;
}
ImuSigmas hg9900() {
  ImuSigmas imu{};
  imu.vrw_mps_rsqrts = 20e-6 * kG0;
  imu.arw_rad_rsqrts = 0.002 * kDegPerRootHour;
  imu.accel_bias_mps2 = 25e-6 * kG0;
  imu.gyro_bias_radps = 0.003 * kDegPerHour;
  imu.accel_bias_tau_s = imu.gyro_bias_tau_s = 3600.0;
  return with_config_initial(imu);
}
ImuSigmas hg1700() {
  ImuSigmas imu{};
  imu.vrw_mps_rsqrts = 0.065 * 0.3048 / 60.0;
  imu.arw_rad_rsqrts = 0.125 * kDegPerRootHour;
  imu.accel_bias_mps2 = 1e-3 * kG0;
  imu.gyro_bias_radps = 1.0 * kDegPerHour;
  imu.accel_bias_tau_s = imu.gyro_bias_tau_s = 3600.0;
  return with_config_initial(imu);
}

struct Figure8Attitude {
  SchulerLoop loop;
  double dt_s;
  std::vector<Eigen::Vector3d> north_row, east_row;  // rows of C_b^n on [0, 390] s
};

Figure8Attitude figure8_attitude() {
  const Table truth = read_csv(kSourceDir / "data" / "figure8_truth.csv");
  const auto& t = truth.col("t");
  Figure8Attitude a;
  a.loop = schuler_loop_at(truth.col("lat_deg")[0] * kPi / 180.0, truth.col("alt_m")[0]);
  a.dt_s = t[1] - t[0];
  for (std::size_t i = 0; i < t.size() && t[i] <= kT_s + 1e-9; ++i) {
    EXPECT_NEAR(t[i], static_cast<double>(i) * a.dt_s, 1e-9) << "figure-eight truth is not uniformly sampled";
    const Eigen::Matrix3d C_b_n = dcm_from_euler(truth.col("roll_deg")[i] * kPi / 180.0,
                                                 truth.col("pitch_deg")[i] * kPi / 180.0,
                                                 truth.col("yaw_deg")[i] * kPi / 180.0);
    a.north_row.push_back(C_b_n.row(0).transpose());
    a.east_row.push_back(C_b_n.row(1).transpose());
  }
  EXPECT_NEAR(static_cast<double>(a.north_row.size() - 1) * a.dt_s, kT_s, 1e-9);
  return a;
}

double final_sigma(const RunOutput& run, const std::string& state) { return run.covariance.col(state).back(); }

TEST(CovarianceE2eImuOnly, Hg9900HorizontalSigmaMatchesSchulerClosedForms) {
  pntfuse::test::TempDir work;
  const RunOutput run = run_pntfuse(kConfigs / "figure8_imu_only_hg9900.yaml", work.path(), "hg9900");
  ASSERT_EQ(run.command.exit_code, 0);
  ASSERT_NEAR(run.covariance.col("t").back(), kT_s, 1e-9);
  const Figure8Attitude a = figure8_attitude();

  // (1) The brief's four stationary closed forms, RSS, at the config's initial σ: per axis
  // 146.2 m (tilt) ⊕ 14.4 m (accel bias) ⊕ 1.35 m (gyro bias) ⊕ 0.11 m (velocity) = 146.94 m.
  // Bound 2 %, from what they leave out: (a) the accel bias is fixed in body axes and the
  // figure-eight turns (25° bank, one turn per ≈ 140 s) rotate its N/E projection, which averages
  // it out — at most its whole 14.4² share, 0.5 %; (b) the noise terms (ARW 3.8 m, VRW 0.85 m,
  // bias drives 3.7 m, in quadrature 5.4 m) add ≤ 0.07 %; (c) the heading error (2e-4 rad) times
  // the turn specific force g·tan 25° rotates with the heading, ≤ ψ·g·tan25°/ω_turn² ≈ 0.4 m;
  // (d) Earth rate turns the N/E errors into each other by Ω sin L·t = 0.018 rad, which leaves
  // equal N/E σ unchanged to 2e-4, and couples heading into tilt by Ω cos L ψ_d ≈ 1e-8 rad/s ≈ a
  // gyro bias worth < 1 m.
  const SchulerBudget closed = stationary_closed_forms(a.loop, hg9900(), kT_s);
  const double closed_sigma = std::sqrt(closed.total());
  EXPECT_NEAR(std::sqrt(closed.tilt0), 146.2, 0.1);  // R ψ0 (1 − cos ω_s t), ω_s t = 0.4836
  for (const char* axis : {"ins.pos_n", "ins.pos_e"})
    EXPECT_NEAR(final_sigma(run, axis) / closed_sigma, 1.0, 0.02) << axis << " closed forms " << closed_sigma;
  const double horizontal = run.horizontal_sigma().back();
  EXPECT_NEAR(horizontal / (std::sqrt(2.0) * closed_sigma), 1.0, 0.02);

  // (2) With the body-axis biases projected through the truth attitude and the noise terms
  // included ((a) and (b) modelled), only (c) and (d) remain: ≤ 0.4 m + 2e-4 → bound 0.5 %.
  const double north = std::sqrt(attitude_aware_budget(a.loop, hg9900(), a.north_row, a.dt_s).total());
  const double east = std::sqrt(attitude_aware_budget(a.loop, hg9900(), a.east_row, a.dt_s).total());
  EXPECT_NEAR(final_sigma(run, "ins.pos_n") / north, 1.0, 0.005) << north;
  EXPECT_NEAR(final_sigma(run, "ins.pos_e") / east, 1.0, 0.005) << east;
  std::printf("hg9900 at 390 s: pos_n %.4f m pos_e %.4f m; closed forms %.4f m, attitude-aware N %.4f E %.4f m\n",
              final_sigma(run, "ins.pos_n"), final_sigma(run, "ins.pos_e"), closed_sigma, north, east);
}

TEST(CovarianceE2eImuOnly, Hg1700OverHg9900RatioFollowsTheBiasAndArwTerms) {
  pntfuse::test::TempDir work;
  const RunOutput nav = run_pntfuse(kConfigs / "figure8_imu_only_hg9900.yaml", work.path(), "hg9900");
  const RunOutput tactical = run_pntfuse(kConfigs / "figure8_imu_only_hg1700.yaml", work.path(), "hg1700");
  ASSERT_EQ(nav.command.exit_code, 0);
  ASSERT_EQ(tactical.command.exit_code, 0);
  const Figure8Attitude a = figure8_attitude();

  // HG1700 per axis: ARW 236 m, accel-bias drive (1 mg FOGM) 45 m, gyro-bias drive (1 °/h) 25 m,
  // initial tilt 146 m. The same 0.5 % bound as for HG9900 applies: the ARW is white (rotation-
  // invariant), the heading error is larger (8.8e-4 rad) but its rotating coupling ≈ 1.9 m enters
  // in quadrature with 282 m.
  const SchulerBudget n1700 = attitude_aware_budget(a.loop, hg1700(), a.north_row, a.dt_s);
  const SchulerBudget e1700 = attitude_aware_budget(a.loop, hg1700(), a.east_row, a.dt_s);
  EXPECT_NEAR(std::sqrt(n1700.arw), 236.0, 0.5);
  EXPECT_NEAR(final_sigma(tactical, "ins.pos_n") / std::sqrt(n1700.total()), 1.0, 0.005);
  EXPECT_NEAR(final_sigma(tactical, "ins.pos_e") / std::sqrt(e1700.total()), 1.0, 0.005);

  const double h_nav = nav.horizontal_sigma().back();
  const double h_tactical = tactical.horizontal_sigma().back();
  const double measured_ratio = h_tactical / h_nav;
  const double predicted_ratio =
      std::sqrt((n1700.total() + e1700.total()) /
                (attitude_aware_budget(a.loop, hg9900(), a.north_row, a.dt_s).total() +
                 attitude_aware_budget(a.loop, hg9900(), a.east_row, a.dt_s).total()));
  EXPECT_NEAR(measured_ratio / predicted_ratio, 1.0, 0.005);
  // Frame check: were the biases fixed in the navigation frame (no turns), the HG1700 bias drives
  // would be 149 m and 80 m instead of 45 m and 25 m and the ratio 2.21 instead of 1.93; the model
  // keeps biases in body axes, so the measured ratio must be well below that.
  const std::vector<Eigen::Vector3d> fixed(a.north_row.size(), Eigen::Vector3d::UnitX());
  const double nav_fixed_ratio = std::sqrt(attitude_aware_budget(a.loop, hg1700(), fixed, a.dt_s).total() /
                                           attitude_aware_budget(a.loop, hg9900(), fixed, a.dt_s).total());
  EXPECT_LT(measured_ratio, 0.95 * nav_fixed_ratio);
  EXPECT_GT(measured_ratio, 1.5);
  std::printf("hg1700 at 390 s: pos_n %.4f pos_e %.4f m; horizontal ratio hg1700/hg9900 %.5f, predicted %.5f "
              "(nav-fixed biases %.4f)\n",
              final_sigma(tactical, "ins.pos_n"), final_sigma(tactical, "ins.pos_e"), measured_ratio, predicted_ratio,
              nav_fixed_ratio);
}

}  // namespace
}  // namespace pntfuse::e2e
