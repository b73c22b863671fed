// Monte Carlo mode, fast checks (label unit): determinism across thread counts, agreement with
// the covariance analysis for a single linear error source, bad-input errors.
#include "mc_test_util.hpp"

#include <pntfuse/runtime/modes.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace {

using namespace pntfuse;
using namespace pntfuse::runtime;

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

Eigen::Index column(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t j = 0; j < names.size(); ++j)
    if (names[j] == name) return static_cast<Eigen::Index>(j);
  ADD_FAILURE() << "no state " << name;
  return 0;
}

// Figure-eight, HG9900 + baro + Doppler LiDAR, closed loop, 20 s, 7 runs: the files written
// with 1, 2 and 3 threads are byte-identical.
TEST(MonteCarlo, BitIdenticalForAnyThreadCount) {
  const test::LoadedScenario sc = test::load(
      "figure8_doppler_lidar_mc.yaml", {"trajectory.duration=20", "monte_carlo.runs=7", "monte_carlo.saved_runs=2"});
  const Trajectory truth = sc.truth();
  std::string reference_csv, reference_run;
  for (int threads : {1, 2, 3}) {
    const auto dir = test::temp_dir("determinism_" + std::to_string(threads));
    RunOptions options;
    options.output_dir = dir;
    options.threads = threads;
    options.progress = false;
    run_monte_carlo_mode(plan_run(sc.resolved, truth), truth, options, std::chrono::steady_clock::now());
    const std::string csv = read_file(dir / "monte_carlo.csv");
    const std::string run1 = read_file(dir / "runs" / "run_0001.csv");
    ASSERT_GT(csv.size(), 1000u);
    EXPECT_FALSE(std::filesystem::exists(dir / "runs" / "run_0002.csv"));
    if (threads == 1) {
      reference_csv = csv;
      reference_run = run1;
    } else {
      EXPECT_EQ(csv, reference_csv) << threads << " threads";
      EXPECT_EQ(run1, reference_run) << threads << " threads";
    }
    std::filesystem::remove_all(dir);
  }
}

// No aiding, error-free IMU, only an initial horizontal velocity error (0.1 m/s N and E): the
// INS error is linear in the drawn δv, so at every epoch the ensemble std over the
// covariance-analysis σ equals its value at t0 (the sample std of the draw over 0.1 m/s) up to
// the linearization error of the Pinson model; the filter's own σ equals the analysis σ.
TEST(MonteCarlo, InitialVelocityErrorOnlyReproducesTheCovariance) {
  const long runs = 20;
  const test::LoadedScenario sc = test::load(
      "figure8_doppler_lidar_mc.yaml",
      {"trajectory.duration=40", "monte_carlo.runs=" + std::to_string(runs), "measurements=[]",
       "fusion.feedback.enabled=false",
       "state_blocks[0].imu={accel_random_walk_sigma: 0, gyro_random_walk_sigma: 0, accel_bias_sigma: 0,"
       " accel_bias_tau: 3600, gyro_bias_sigma: 0, gyro_bias_tau: 3600}",
       "state_blocks[0].initial_sigma={position: 0, velocity: [0.1, 0.1, 0], tilt: 0, accel_bias: 0,"
       " gyro_bias: 0}"});
  const Trajectory truth = sc.truth();
  const CovarianceResult cov = run_covariance_analysis(sc.resolved, truth, false);
  MonteCarloSettings settings;
  settings.threads = 2;
  const MonteCarloResult mc = run_monte_carlo(sc.resolved, truth, settings);
  ASSERT_EQ(mc.runs_completed, runs);
  ASSERT_EQ(mc.t_s, cov.t_s);
  ASSERT_EQ(mc.t_s.size(), 41u);

  const Eigen::Index vel_n = column(mc.state_names, "ins.vel_n"), vel_e = column(mc.state_names, "ins.vel_e");
  const double r_n = mc.std(0, vel_n) / 0.1, r_e = mc.std(0, vel_e) / 0.1;
  EXPECT_NEAR(cov.sigma(0, vel_n), 0.1, 1e-12);
  // The draw itself is a sample of N(0, 0.1²): its std within 3.5 sampling σ.
  EXPECT_NEAR(r_n, 1.0, 3.5 * test::sampling_sigma_of_std(runs));
  EXPECT_NEAR(r_e, 1.0, 3.5 * test::sampling_sigma_of_std(runs));

  const Eigen::Index last = static_cast<Eigen::Index>(mc.t_s.size()) - 1;
  struct Check {
    const char* state;
    double ratio;
  };
  for (const Check& c : {Check{"ins.pos_n", r_n}, Check{"ins.vel_n", r_n}, Check{"ins.pos_e", r_e},
                         Check{"ins.vel_e", r_e}}) {
    const Eigen::Index j = column(mc.state_names, c.state);
    for (Eigen::Index e = 1; e <= last; ++e) {
      ASSERT_GT(cov.sigma(e, j), 0.0) << c.state;
      EXPECT_NEAR(mc.std(e, j) / cov.sigma(e, j), c.ratio, 2e-3) << c.state << " at t = " << mc.t_s[e];
      EXPECT_NEAR(mc.sigma(e, j) / cov.sigma(e, j), 1.0, 1e-4) << c.state << " at t = " << mc.t_s[e];
    }
  }
  // Position error after 40 s ≈ 0.1 m/s · 40 s (Schuler and Coriolis terms are ~0.1% here).
  EXPECT_NEAR(cov.sigma(last, column(mc.state_names, "ins.pos_n")), 4.0, 0.03);
  // Two random sources, no process noise: P has rank 2 and the NEES is χ²(2) per run.
  for (Eigen::Index e = 1; e <= last; ++e) {
    EXPECT_EQ(mc.nees_dof(e), 2) << "t = " << mc.t_s[e];
    EXPECT_NEAR(mc.nees_mean(e), 2.0, 3.5 * 2.0 / std::sqrt(static_cast<double>(runs)));
  }
}

// A random-process block (FOGM, σ 2, τ 2 s) next to the INS, never measured: its estimate
// stays 0, so the error is minus the simulated truth, which Monte Carlo draws from P0 and
// propagates with the block's Φ and Qd (IMU at 10 Hz: the INS is irrelevant here). After 5 τ
// the truth has forgotten its initial draw, so a wrong Qd shows as an RMS away from σ = 2.
TEST(MonteCarlo, RandomProcessTruthFollowsItsModel) {
  const long runs = 30;
  const test::LoadedScenario sc = test::load(
      "figure8_doppler_lidar_mc.yaml",
      {"trajectory.duration=40", "monte_carlo.runs=" + std::to_string(runs), "measurements=[]",
       "fusion.feedback.enabled=false", "monte_carlo.imu_rate=10",
       "state_blocks=[{plugin: pinson15_ned, label: ins, imu: hg9900}, {plugin: fogm, label: bias, sigma: 2.0,"
       " tau: 2}]"});
  const Trajectory truth = sc.truth();
  MonteCarloSettings settings;
  settings.threads = 2;
  const MonteCarloResult mc = run_monte_carlo(sc.resolved, truth, settings);
  const Eigen::Index j = column(mc.state_names, "bias.value");
  const double bound = 3.5 * test::sampling_sigma_of_std(runs);
  double late_variance = 0.0;
  int late = 0;
  for (std::size_t e = 0; e < mc.t_s.size(); ++e) {
    const auto i = static_cast<Eigen::Index>(e);
    EXPECT_NEAR(mc.sigma(i, j), 2.0, 1e-9) << "t = " << mc.t_s[e];  // stationary FOGM
    EXPECT_NEAR(mc.std(i, j) / 2.0, 1.0, bound) << "t = " << mc.t_s[e];
    EXPECT_LT(std::abs(mc.mean(i, j)), 3.5 * 2.0 / std::sqrt(static_cast<double>(runs))) << "t = " << mc.t_s[e];
    if (mc.t_s[e] >= mc.t_s.front() + 10.0) {
      late_variance += mc.std(i, j) * mc.std(i, j);
      ++late;
    }
  }
  // Pooled over 30 runs x 30 epochs 1 s apart (lag-1 correlation e^-0.5): ~400 effective
  // samples, relative sampling σ of the RMS ≈ 0.035.
  EXPECT_NEAR(std::sqrt(late_variance / late) / 2.0, 1.0, 0.1);
}

std::string config_error_message(const std::vector<std::string>& overrides) {
  const test::LoadedScenario sc = test::load("figure8_doppler_lidar_mc.yaml", overrides);
  try {
    run_monte_carlo(sc.resolved, sc.truth(), {});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

TEST(MonteCarlo, TimesOffTheImuGridAreConfigErrorsNamingTheKey) {
  const std::string dt = config_error_message({"propagation.dt=0.015"});
  EXPECT_NE(dt.find("propagation.dt"), std::string::npos) << dt;
  EXPECT_NE(dt.find("figure8_doppler_lidar_mc.yaml:"), std::string::npos) << dt;
  EXPECT_NE(dt.find("0.01 s"), std::string::npos) << dt;

  const std::string interval = config_error_message({"measurements[1].interval=0.125"});
  EXPECT_NE(interval.find("measurements[1].interval"), std::string::npos) << interval;

  const std::string duration = config_error_message({"trajectory.duration=20.005"});
  EXPECT_NE(duration.find("trajectory.duration"), std::string::npos) << duration;

  const std::string no_ins = config_error_message(
      {"state_blocks=[{plugin: fogm, label: b, sigma: 1, tau: 10}]", "measurements=[]"});
  EXPECT_NE(no_ins.find("inertial"), std::string::npos) << no_ins;
}

}  // namespace
