// Error budget: switching a noise source off removes exactly its budget contribution when no
// measurement is processed (IMU only), and only reduces the variance when there is aiding.
#include "support.hpp"

#include <cmath>
#include <cstdio>

namespace pntfuse::e2e {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The HG9900 preset written out as an `imu:` map (figures of docs/models/pinson15.md "Presets";
// VRW 20 µg/√Hz), with the angle random walk optionally switched off.
std::string hg9900_map(bool with_arw) {
  char text[512];
  std::snprintf(text, sizeof text,
                "{accel_random_walk_sigma: %.17g, gyro_random_walk_sigma: %.17g, accel_bias_sigma: %.17g, "
                "accel_bias_tau: 3600, gyro_bias_sigma: %.17g, gyro_bias_tau: 3600}",
                20e-6 * 9.80665, with_arw ? 0.002 * kPi / 180.0 / 60.0 : 0.0, 25e-6 * 9.80665,
                0.003 * kPi / 180.0 / 3600.0);
  return text;
}

// A shipped config with its `imu: hg9900` line replaced by `imu: <map>`, in the work dir, with
// the truth path made absolute.
fs::path with_imu(const std::string& config, const fs::path& work, const std::string& name, const std::string& imu) {
  std::vector<std::string> lines = read_lines(kConfigs / config);
  int replaced = 0;
  for (std::string& line : lines) {
    if (line == "    imu: hg9900") {
      line = "    imu: " + imu;
      ++replaced;
    }
    const std::string file_key = "  file: ../data/";
    if (line.rfind(file_key, 0) == 0) line = "  file: " + (kSourceDir / "data" / line.substr(file_key.size())).string();
  }
  EXPECT_EQ(replaced, 1) << config;
  const fs::path out = work / (name + ".yaml");
  write_lines(out, lines);
  return out;
}

double half_ulp9(double x) { return x == 0.0 ? 0.0 : 0.5 * std::pow(10.0, std::floor(std::log10(x)) - 8); }

TEST(CovarianceE2eErrorBudget, SwitchingTheAngleRandomWalkOffRemovesExactlyItsContributionWithoutAiding) {
  pntfuse::test::TempDir work;
  const RunOutput preset = run_pntfuse(kConfigs / "figure8_imu_only_hg9900.yaml", work.path(), "preset", "--set error_budget=true");
  const RunOutput full = run_pntfuse(with_imu("figure8_imu_only_hg9900.yaml", work.path(), "full", hg9900_map(true)),
                               work.path(), "full");
  const RunOutput no_arw = run_pntfuse(with_imu("figure8_imu_only_hg9900.yaml", work.path(), "no_arw", hg9900_map(false)),
                                 work.path(), "no_arw");
  ASSERT_EQ(preset.command.exit_code, 0);
  ASSERT_EQ(full.command.exit_code, 0);
  ASSERT_EQ(no_arw.command.exit_code, 0);
  const Table arw = read_csv(preset.dir / "error_budget" / "ins.angle_random_walk.csv");

  // Without updates P(t) = Σ_sources Φ P_s Φᵀ + Q_s is linear in each source, so dropping the ARW
  // source lowers every variance by exactly its budget entry. Tolerance: half an ulp of each of
  // the three printed %.9g values, squared, plus 1e-12 relative floating point.
  double worst = 0.0, max_share = 0.0;
  for (const std::string& state : preset.covariance.header) {
    if (state == "t") continue;
    const auto& p = preset.covariance.col(state);
    const auto& f = full.covariance.col(state);
    const auto& n = no_arw.covariance.col(state);
    const auto& a = arw.col(state);
    for (std::size_t k = 0; k < p.size(); ++k) {
      ASSERT_NEAR(f[k], p[k], 2 * half_ulp9(p[k]) + 1e-12 * p[k]) << "preset vs map, " << state << " row " << k;
      const double drop = p[k] * p[k] - n[k] * n[k];
      const double allowed = 2 * (p[k] * half_ulp9(p[k]) + n[k] * half_ulp9(n[k]) + a[k] * half_ulp9(a[k])) +
                             1e-12 * p[k] * p[k];
      ASSERT_NEAR(drop, a[k] * a[k], allowed) << state << " row " << k;
      if (p[k] > 0) {
        worst = std::max(worst, std::abs(drop - a[k] * a[k]) / (p[k] * p[k]));
        max_share = std::max(max_share, a[k] * a[k] / (p[k] * p[k]));
      }
    }
  }
  // Not vacuous: the ARW share of the tilt variance at 390 s is ≈ (σ_arw √t / σ_tilt)² =
  // (5.8e-7 · √390 / 1.77e-4)² ≈ 0.004, 4e5 times the tolerance.
  EXPECT_GT(max_share, 0.003);
  std::printf("IMU only, ARW off: worst |drop - ARW contribution| / total variance %.3g (largest ARW share %.4f)\n",
              worst, max_share);
}

TEST(CovarianceE2eErrorBudget, WithAidingSwitchingANoiseSourceOffOnlyLowersTheVariance) {
  pntfuse::test::TempDir work;
  const RunOutput preset = run_pntfuse(kConfigs / "figure8_doppler_lidar.yaml", work.path(), "preset", "--set error_budget=true");
  const RunOutput no_arw = run_pntfuse(with_imu("figure8_doppler_lidar.yaml", work.path(), "no_arw", hg9900_map(false)),
                                 work.path(), "no_arw");
  ASSERT_EQ(preset.command.exit_code, 0);
  ASSERT_EQ(no_arw.command.exit_code, 0);
  const Table arw = read_csv(preset.dir / "error_budget" / "ins.angle_random_walk.csv");
  // Not exact with updates: the gains K come from the total P, so without the ARW the filter
  // weighs the measurements differently, which changes how every other source is attenuated by
  // (I − KH) and how much sensor noise K R Kᵀ comes in. The Riccati recursion is monotone in Q,
  // though: less process noise never raises a variance.
  double largest_mismatch = 0.0;
  for (const std::string& state : preset.covariance.header) {
    if (state == "t") continue;
    const auto& p = preset.covariance.col(state);
    const auto& n = no_arw.covariance.col(state);
    for (std::size_t k = 0; k < p.size(); ++k) ASSERT_LE(n[k], p[k] * (1 + 1e-8) + 1e-15) << state << " row " << k;
    const double total = p.back() * p.back();
    if (total > 0)
      largest_mismatch = std::max(largest_mismatch,
                                  std::abs(total - n.back() * n.back() - arw.col(state).back() * arw.col(state).back()) / total);
  }
  EXPECT_LT(no_arw.covariance.col("ins.tilt_d").back(), preset.covariance.col("ins.tilt_d").back());
  std::printf("Doppler LiDAR, ARW off: largest |drop - ARW contribution| / total at 390 s %.3g (not exact: gains change)\n",
              largest_mismatch);
}

}  // namespace
}  // namespace pntfuse::e2e
