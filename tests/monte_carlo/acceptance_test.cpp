// Monte Carlo acceptance checks, small-run versions (label e2e): the shipped figure-eight
// scenario (HG9900 + baro + Doppler LiDAR, closed loop, 390 s) with 60 runs. The bounds come
// from the sampling distribution of the statistics over N runs: a sample std has relative
// sampling σ ≈ 1/√(2(N−1)) (0.092 for N = 60), a sample mean σ/√N.
#include "mc_test_util.hpp"

#include <gtest/gtest.h>

#include <optional>

namespace {

using namespace pntfuse;
using namespace pntfuse::runtime;

constexpr long kRuns = 60;
constexpr double kSettle_s = 10.0;

struct Outcome {
  CovarianceResult cov;
  MonteCarloResult mc;
};

Outcome run_figure8(const std::string& strategy) {
  const test::LoadedScenario sc = test::load(
      "figure8_doppler_lidar_mc.yaml", {"monte_carlo.runs=" + std::to_string(kRuns), "fusion.strategy=" + strategy});
  const Trajectory truth = sc.truth();
  Outcome out{run_covariance_analysis(sc.resolved, truth, false), {}};
  MonteCarloSettings settings;
  settings.threads = 2;
  out.mc = run_monte_carlo(sc.resolved, truth, settings);
  return out;
}

const Outcome& ekf() {
  static const Outcome outcome = run_figure8("ekf");
  return outcome;
}

bool navigation_state(const std::string& name) {
  for (const char* prefix : {"ins.pos_", "ins.vel_", "ins.tilt_"})
    if (name.rfind(prefix, 0) == 0) return true;
  return false;
}

TEST(MonteCarloAcceptance, Figure8EnsembleAgreesWithCovarianceAnalysis) {
  const Outcome& o = ekf();
  ASSERT_EQ(o.mc.runs_completed, kRuns);
  ASSERT_EQ(o.mc.t_s, o.cov.t_s);
  const double s = test::sampling_sigma_of_std(kRuns);
  const double N = static_cast<double>(kRuns);
  int checked = 0;
  for (std::size_t jj = 0; jj < o.mc.state_names.size(); ++jj) {
    const std::string& name = o.mc.state_names[jj];
    if (!navigation_state(name)) continue;
    const auto j = static_cast<Eigen::Index>(jj);
    double ratio_sum = 0.0, worst = 0.0, worst_mean = 0.0;
    int epochs = 0;
    for (std::size_t e = 0; e < o.mc.t_s.size(); ++e) {
      const auto i = static_cast<Eigen::Index>(e);
      const double sigma = o.cov.sigma(i, j);
      if (o.mc.t_s[e] < o.mc.t_s.front() + kSettle_s || !(sigma > 0.0)) continue;
      const double ratio = o.mc.std(i, j) / sigma;
      ratio_sum += ratio;
      worst = std::max(worst, std::abs(ratio - 1.0));
      worst_mean = std::max(worst_mean, std::abs(o.mc.mean(i, j)) / (sigma / std::sqrt(N)));
      ++epochs;
    }
    ASSERT_GT(epochs, 300) << name;
    const double ratio_mean = ratio_sum / epochs;
    // Every epoch: the 15% model bound plus 3 sampling σ; over time: 3 sampling σ plus 5%.
    EXPECT_LT(worst, 0.15 + 3.0 * s) << name;
    EXPECT_NEAR(ratio_mean, 1.0, 0.05 + 3.0 * s) << name;
    EXPECT_LT(worst_mean, 3.5) << name;
    std::printf("%-14s std/sigma mean %.3f, max |ratio-1| %.3f, max |mean|/(sigma/sqrtN) %.2f\n", name.c_str(),
                ratio_mean, worst, worst_mean);
    ++checked;
  }
  EXPECT_EQ(checked, 9);
}

// The Monte Carlo filter linearizes about its (corrected) INS, the covariance analysis about the
// truth; for this scenario the difference in σ is far below 1%.
TEST(MonteCarloAcceptance, FilterSigmaEqualsCovarianceAnalysisSigma) {
  const Outcome& o = ekf();
  double worst = 0.0;
  for (Eigen::Index i = 0; i < o.mc.sigma.rows(); ++i)
    for (Eigen::Index j = 0; j < o.mc.sigma.cols(); ++j)
      if (o.cov.sigma(i, j) > 0.0) worst = std::max(worst, std::abs(o.mc.sigma(i, j) / o.cov.sigma(i, j) - 1.0));
  EXPECT_LT(worst, 0.01);
  std::printf("max |filter sigma / covariance sigma - 1| = %.2e\n", worst);
}

// NEES (x̃ᵀP⁺x̃ averaged over the runs) inside its chi-square 95% band at most epochs.
TEST(MonteCarloAcceptance, NeesConsistent) {
  const Outcome& o = ekf();
  const double N = static_cast<double>(kRuns);
  int inside = 0, epochs = 0;
  double sum = 0.0, dof_sum = 0.0;
  for (Eigen::Index i = 0; i < o.mc.nees_mean.size(); ++i) {
    if (o.mc.nees_dof(i) == 0) continue;
    const auto band = chi_square_band95(N * o.mc.nees_dof(i));
    const double v = o.mc.nees_mean(i);
    inside += (v >= band.first / N && v <= band.second / N) ? 1 : 0;
    sum += v;
    dof_sum += o.mc.nees_dof(i);
    ++epochs;
  }
  const double fraction = static_cast<double>(inside) / epochs;
  std::printf("NEES mean %.2f (mean dof %.2f), fraction of epochs inside the 95%% band %.3f\n", sum / epochs,
              dof_sum / epochs, fraction);
  EXPECT_NEAR(sum / epochs, dof_sum / epochs, 0.1 * dof_sum / epochs);
  EXPECT_GT(fraction, 0.8);
}

// Same seed: the runs see the same IMU and sensor noise, so EKF and UKF ensembles are paired and
// differ by far less than the sampling error (which they must also be within). Measured: std
// and σ agree to ≤ 1e-7 relative (the models are nearly linear over the filter's spread).
TEST(MonteCarloAcceptance, UkfGivesTheSameStatisticsAsEkf) {
  const Outcome& e = ekf();
  const Outcome u = run_figure8("ukf");
  ASSERT_EQ(u.mc.runs_completed, kRuns);
  const double s = test::sampling_sigma_of_std(kRuns);
  for (std::size_t jj = 0; jj < e.mc.state_names.size(); ++jj) {
    const auto j = static_cast<Eigen::Index>(jj);
    double worst = 0.0, worst_sigma = 0.0;
    for (std::size_t t = 0; t < e.mc.t_s.size(); ++t) {
      const auto i = static_cast<Eigen::Index>(t);
      if (e.mc.t_s[t] < e.mc.t_s.front() + kSettle_s || !(e.mc.std(i, j) > 0.0)) continue;
      worst = std::max(worst, std::abs(u.mc.std(i, j) / e.mc.std(i, j) - 1.0));
      worst_sigma = std::max(worst_sigma, std::abs(u.mc.sigma(i, j) / e.mc.sigma(i, j) - 1.0));
    }
    EXPECT_LT(worst, 3.0 * s) << e.mc.state_names[jj];
    EXPECT_LT(worst, 1e-4) << e.mc.state_names[jj];
    EXPECT_LT(worst_sigma, 1e-4) << e.mc.state_names[jj];
    std::printf("%-20s max |std_ukf/std_ekf - 1| %.2e, sigma %.2e\n", e.mc.state_names[jj].c_str(), worst,
                worst_sigma);
  }
}

}  // namespace

namespace {

// Ottawa, GPS until 3500 s, then baro only; HG9900; 7000 s at a 10 Hz IMU (cheap), 3 runs.
test::LoadedScenario ottawa_outage(bool feedback) {
  return test::load("ottawa_gps_outage.yaml",
                    {"mode=monte_carlo", "monte_carlo={runs: 3, imu_rate: 10}", "trajectory.duration=7000",
                     std::string("fusion.feedback={enabled: ") + (feedback ? "true" : "false") + "}"});
}

// Feed-forward over a long outage: the uncorrected INS leaves the region where the error model
// linearized about it holds (the vertical channel grows like e^(t/570 s)); every run must be
// flagged as diverged after the outage starts, never averaged into the statistics, and the
// mode must fail instead of writing them.
TEST(MonteCarloDivergence, FeedForwardOverALongOutageIsDetectedAndNotAveraged) {
  const test::LoadedScenario sc = ottawa_outage(false);
  const Trajectory truth = sc.truth();
  MonteCarloSettings settings;
  settings.threads = 2;
  const MonteCarloResult mc = run_monte_carlo(sc.resolved, truth, settings);
  EXPECT_EQ(mc.runs_completed, 3);
  ASSERT_EQ(mc.diverged.size(), 3u);
  for (const DivergedRun& d : mc.diverged) {
    EXPECT_GT(d.t_s - truth.start_time_s(), 3500.0) << d.reason;
    EXPECT_NE(d.reason.find("NEES"), std::string::npos) << d.reason;
  }
  EXPECT_EQ(mc.runs_in_statistics(), 0);

  const auto dir = test::temp_dir("diverged");
  RunOptions options;
  options.output_dir = dir;
  options.threads = 2;
  options.progress = false;
  try {
    run_monte_carlo_mode(plan_run(sc.resolved, truth), truth, options, std::chrono::steady_clock::now());
    ADD_FAILURE() << "a Monte Carlo whose runs all diverged succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("all 3 runs diverged"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "monte_carlo.csv"));
  std::filesystem::remove_all(dir);
}

// The default (closed loop) over the same flight stays consistent: no run diverges and the
// NEES averaged over time is near its dof.
TEST(MonteCarloDivergence, ClosedLoopOverTheSameOutageStaysConsistent) {
  const test::LoadedScenario sc = ottawa_outage(true);
  MonteCarloSettings settings;
  settings.threads = 2;
  const MonteCarloResult mc = run_monte_carlo(sc.resolved, sc.truth(), settings);
  EXPECT_TRUE(mc.diverged.empty());
  ASSERT_EQ(mc.runs_in_statistics(), 3);
  double nees = 0.0, dof = 0.0;
  for (Eigen::Index e = 0; e < mc.nees_mean.size(); ++e) {
    nees += mc.nees_mean(e);
    dof += mc.nees_dof(e);
  }
  // 3 runs x 7000 correlated epochs: the time-averaged NEES / dof is within ±50% of 1 unless
  // the filter is inconsistent (feed-forward reaches 1e3 and more).
  EXPECT_NEAR(nees / dof, 1.0, 0.5);
}

}  // namespace
