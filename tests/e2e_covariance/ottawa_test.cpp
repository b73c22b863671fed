// Ottawa survey flight (thesis ch. IV): GPS outage from 3500 s, then MagNav, then MagNav + LiDAR
// with the error budget.
#include "schuler_model.hpp"
#include "support.hpp"

#include <pntfuse/earth.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace pntfuse::e2e {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kOutage_s = 3500.0;
constexpr double kGpsSigma_m = 10.0;
constexpr double kMagSigma_nT = 10.0;
const fs::path kTruth = fs::path(PNTFUSE_GENERATED_DATA_DIR) / "ottawa_truth.csv";
const fs::path kMap = fs::path(PNTFUSE_GENERATED_DATA_DIR) / "ottawa_anomaly.asc";

double max_from(const std::vector<double>& v, std::size_t from) {
  return *std::max_element(v.begin() + static_cast<long>(from), v.end());
}

// RMS of the horizontal map gradient |∇ΔT| (nT/m) along the truth track after the outage,
// central differences of the ESRI grid at the cell under each 10th truth sample.
double gradient_rms_after_outage_nT_per_m() {
  std::ifstream in(kMap);
  std::string key;
  double ncols = 0, nrows = 0, xll = 0, yll = 0, cell = 0;
  in >> key >> ncols >> key >> nrows >> key >> xll >> key >> yll >> key >> cell;
  EXPECT_EQ(key, "cellsize");
  const int nc = static_cast<int>(ncols), nr = static_cast<int>(nrows);
  std::vector<double> grid(static_cast<std::size_t>(nc) * nr);
  for (double& v : grid) in >> v;
  EXPECT_TRUE(in) << "cannot read " << kMap;
  const auto at = [&](int row, int col) { return grid[static_cast<std::size_t>(row) * nc + col]; };
  const Table truth = read_csv(kTruth);
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < truth.rows(); i += 10) {
    if (truth.col("t")[i] < kOutage_s) continue;
    const double lat = truth.col("lat_deg")[i], lon = truth.col("lon_deg")[i];
    const int col = static_cast<int>((lon - xll) / cell);
    const int row = nr - 1 - static_cast<int>((lat - yll) / cell);  // rows run north to south
    if (col < 1 || col >= nc - 1 || row < 1 || row >= nr - 1) continue;
    const double dy_m = cell * kPi / 180.0 * earth::meridian_radius_m(lat * kPi / 180.0);
    const double dx_m = cell * kPi / 180.0 * earth::transverse_radius_m(lat * kPi / 180.0) * std::cos(lat * kPi / 180.0);
    const double d_north = (at(row - 1, col) - at(row + 1, col)) / (2 * dy_m);
    const double d_east = (at(row, col + 1) - at(row, col - 1)) / (2 * dx_m);
    sum += d_north * d_north + d_east * d_east;
    ++count;
  }
  EXPECT_GT(count, 500);
  return std::sqrt(sum / count);
}

TEST(CovarianceE2eOttawa, GpsOutageMakesThePositionSigmaGrowFromTheOutageOn) {
  pntfuse::test::TempDir work;
  const RunOutput run = run_pntfuse(kConfigs / "ottawa_gps_outage.yaml", work.path(), "outage");
  ASSERT_EQ(run.command.exit_code, 0);
  // Schedule rule t0 + k·T inside [from, to] inclusive: GPS at 0, 1, ..., 3500 → 3501; baro
  // over the whole 3 h truth [0, 10800] → 10801, one per epoch.
  EXPECT_EQ(run.summary_number("updates", "gps"), 3501);
  EXPECT_EQ(run.summary_number("updates", "baro"), 10801);
  EXPECT_EQ(run.summary_number("skipped", "gps"), 0);
  const auto& t = run.covariance.col("t");
  ASSERT_EQ(t.size(), 10801u);
  const std::vector<double> h = run.horizontal_sigma();

  // With GPS: below the GPS σ, and above what 1 m initial σ plus N GPS fixes of a perfectly
  // known-motion vehicle would give, √2 / √(1 + N/σ_gps²) (anything else only adds error). At
  // t = 0 (one fix, no propagation yet) that is exactly the posterior.
  const auto known_motion = [](double fixes) { return std::sqrt(2.0 / (1.0 + fixes / (kGpsSigma_m * kGpsSigma_m))); };
  EXPECT_NEAR(h[0], known_motion(1), 1e-8);
  for (std::size_t k = 1; k <= 3500; ++k) {
    ASSERT_LT(h[k], kGpsSigma_m) << "t = " << t[k];
    ASSERT_GT(h[k], known_motion(k + 1.0)) << "t = " << t[k];
  }
  // Outage: the errors left at 3500 s (tilt, velocity, biases) grow as R(1 − cos ω_s τ),
  // sin(ω_s τ)/ω_s, R(τ − sin(ω_s τ)/ω_s) — all increasing for τ < T_s/4 and the dominant tilt
  // and gyro terms up to T_s/2 — so σ increases strictly over [3510 s, 3500 s + T_s/2]. Later the
  // Schuler oscillation of the tilt term can pause it (it does near 6500 s and 8900 s), but over
  // any full Schuler period the secular terms (gyro bias, noise) make it grow.
  const Table truth = read_csv(kTruth);
  const std::size_t at_outage = truth.row_at(kOutage_s);
  const SchulerLoop loop =
      schuler_loop_at(truth.col("lat_deg")[at_outage] * kPi / 180.0, truth.col("alt_m")[at_outage]);
  const double schuler_period_s = 2 * kPi / loop.omega_rad_s();  // ≈ 5070 s
  const std::size_t i3500 = run.covariance.row_at(kOutage_s);
  const std::size_t half = run.covariance.row_at(kOutage_s + schuler_period_s / 2);
  for (std::size_t k = run.covariance.row_at(3510.0); k + 10 <= half; k += 10)
    ASSERT_GT(h[k + 10], h[k]) << "t = " << t[k];
  const auto period_rows = static_cast<std::size_t>(std::lround(schuler_period_s / (t[1] - t[0])));
  for (std::size_t k = i3500; k + period_rows < h.size(); k += 10)
    ASSERT_GT(h[k + period_rows], h[k]) << "t = " << t[k];
  EXPECT_DOUBLE_EQ(max_from(h, i3500), h.back());
  EXPECT_GT(h.back(), 100 * h[i3500]);
  std::printf("outage: horizontal sigma at 3500 s %.4f m, max with GPS %.4f m, end %.3f m; Schuler period %.1f s\n",
              h[i3500], *std::max_element(h.begin(), h.begin() + 3501), h.back(), schuler_period_s);
}

TEST(CovarianceE2eOttawa, MagNavBoundsThePositionSigmaAfterTheOutage) {
  pntfuse::test::TempDir work;
  const RunOutput outage = run_pntfuse(kConfigs / "ottawa_gps_outage.yaml", work.path(), "outage");
  const RunOutput magnav = run_pntfuse(kConfigs / "ottawa_magnav.yaml", work.path(), "magnav", "--set error_budget=false");
  ASSERT_EQ(outage.command.exit_code, 0);
  ASSERT_EQ(magnav.command.exit_code, 0);
  // The map covers the flight: one magnetometer update per epoch, none skipped.
  const double epochs = magnav.summary_number("updates", "baro");
  EXPECT_EQ(epochs, 10801);
  EXPECT_EQ(magnav.summary_number("skipped", "magnetometer"), 0);
  EXPECT_EQ(magnav.summary_number("updates", "magnetometer"), epochs - magnav.summary_number("skipped", "magnetometer"));

  // One scalar update at σ_mag constrains position along the gradient to σ_mag/|∇| ≈ 93 m (RMS
  // gradient along the track); the gradient direction keeps changing (correlation length ≈ 5.5 km,
  // flown in about a minute), so after the outage the horizontal σ stays under that single-update
  // scale. Within the map bias' 600 s correlation time the aircraft crosses several independent
  // gradient patches, so at the end the σ is at least 2× under it, while the unaided INS has
  // drifted to ≈ 600 m: the ratio must exceed final_outage / (scale/2).
  const double gradient_rms = gradient_rms_after_outage_nT_per_m();
  EXPECT_NEAR(gradient_rms, 0.107, 0.03);  // docs/data.md: RMS 0.107 nT/m over the whole map
  const double scale_m = kMagSigma_nT / gradient_rms;
  const std::vector<double> h_mag = magnav.horizontal_sigma();
  const std::vector<double> h_ins = outage.horizontal_sigma();
  const std::size_t i3500 = magnav.covariance.row_at(kOutage_s);
  EXPECT_LT(max_from(h_mag, i3500), scale_m);
  EXPECT_LT(h_mag.back(), scale_m / 2);
  EXPECT_GT(h_ins.back() / h_mag.back(), h_ins.back() / (scale_m / 2));
  // MagNav never makes anything worse than the GPS-only run (Riccati monotonicity: more data).
  for (std::size_t k = 0; k < h_mag.size(); ++k) ASSERT_LE(h_mag[k], h_ins[k] * (1 + 1e-9)) << k;
  std::printf("magnav: gradient RMS %.4f nT/m, scale %.1f m; horizontal sigma max after outage %.3f m, end %.3f m; "
              "no-MagNav end %.3f m (ratio %.2f)\n",
              gradient_rms, scale_m, max_from(h_mag, i3500), h_mag.back(), h_ins.back(), h_ins.back() / h_mag.back());
}

// Half an ulp of a value printed with `digits` significant digits.
double print_error(double x, int digits) {
  if (x == 0.0) return 0.0;
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(x))) - (digits - 1));
}

TEST(CovarianceE2eOttawa, MagNavPlusLidarAndItsErrorBudget) {
  pntfuse::test::TempDir work;
  const RunOutput magnav = run_pntfuse(kConfigs / "ottawa_magnav.yaml", work.path(), "magnav", "--set error_budget=false");
  const RunOutput both = run_pntfuse(kConfigs / "ottawa_magnav_lidar.yaml", work.path(), "magnav_lidar");
  ASSERT_EQ(magnav.command.exit_code, 0);
  ASSERT_EQ(both.command.exit_code, 0);
  EXPECT_EQ(both.summary_number("updates", "doppler_lidar"), 10801);

  // The LiDAR holds the velocity error at cm/s (vs ≈ 0.1–0.3 m/s with MagNav alone), so the INS
  // drift between informative magnetometer fixes, ∫σ_v, is ~10× smaller and MagNav's position
  // information is no longer diluted by it: ≥ 3× smaller horizontal σ at the end and at the
  // post-outage peak.
  const std::size_t i3500 = both.covariance.row_at(kOutage_s);
  for (const char* v : {"ins.vel_n", "ins.vel_e", "ins.vel_d"}) EXPECT_LT(max_from(both.covariance.col(v), 30), 0.03) << v;
  const std::vector<double> h_both = both.horizontal_sigma();
  const std::vector<double> h_mag = magnav.horizontal_sigma();
  EXPECT_GT(h_mag.back() / h_both.back(), 3.0);
  EXPECT_GT(max_from(h_mag, i3500) / max_from(h_both, i3500), 3.0);
  for (std::size_t k = 0; k < h_mag.size(); ++k) ASSERT_LE(h_both[k], h_mag[k] * (1 + 1e-9)) << k;

  // Error budget: each source's covariance propagates and updates with the same Φ and (I − KH)
  // (Joseph form), so the sources' variances add to the total exactly; what remains is the
  // printing (%.9g for σ and variances: half an ulp of 9 digits, i.e. up to 5e-9 relative on σ,
  // 1e-8 on σ²) and floating point (≤ 1e-12 relative here).
  const std::vector<std::string> budget_lines = read_lines(both.dir / "error_budget.csv");
  ASSERT_EQ(budget_lines.front(), "source,state,final_variance,final_share,peak_variance,peak_share");
  // error_budget.csv has text columns: parsed by hand.
  std::vector<std::string> sources;
  std::map<std::string, double> final_share_sum, final_variance_sum, final_variance_err;
  for (std::size_t i = 1; i < budget_lines.size(); ++i) {
    std::stringstream line(budget_lines[i]);
    std::string source, state, cell;
    std::getline(line, source, ',');
    std::getline(line, state, ',');
    std::getline(line, cell, ',');
    const double final_variance = std::stod(cell);
    std::getline(line, cell, ',');
    final_share_sum[state] += std::stod(cell);
    final_variance_sum[state] += final_variance;
    final_variance_err[state] += print_error(final_variance, 9);
    if (sources.empty() || sources.back() != source) sources.push_back(source);
  }
  EXPECT_EQ(sources.size(), 15u);  // 5 initial + 4 IMU noise + 2 map-bias + 4 sensor noises
  double worst_relative = 0.0;
  for (const auto& [state, share_sum] : final_share_sum) {
    // Shares are printed with %.6g: the sum of ≤ 15 of them is 1 within 5e-6.
    EXPECT_NEAR(share_sum, 1.0, 5e-6) << state;
    const double sigma = both.covariance.col(state).back();
    const double total = sigma * sigma;
    EXPECT_NEAR(final_variance_sum[state], total,
                final_variance_err[state] + 2 * sigma * print_error(sigma, 9) + 1e-12 * total)
        << state;
  }
  std::vector<Table> per_source;
  for (const std::string& s : sources) per_source.push_back(read_csv(both.dir / "error_budget" / (s + ".csv")));
  for (const std::string& state : both.covariance.header) {
    if (state == "t") continue;
    const auto& sigma = both.covariance.col(state);
    for (std::size_t k = 0; k < sigma.size(); k += 7) {
      double sum = 0.0, allowed = 2 * sigma[k] * print_error(sigma[k], 9) + 1e-12 * sigma[k] * sigma[k];
      for (const Table& src : per_source) {
        const double s = src.col(state)[k];
        sum += s * s;
        allowed += 2 * s * print_error(s, 9);
      }
      const double total = sigma[k] * sigma[k];
      ASSERT_NEAR(sum, total, allowed) << state << " at t = " << both.covariance.col("t")[k];
      if (total > 0) worst_relative = std::max(worst_relative, std::abs(sum - total) / total);
    }
  }
  std::printf("magnav+lidar: horizontal sigma end %.4f m (MagNav alone %.4f), post-outage max %.4f m (%.4f); budget: "
              "worst |sum - total|/total %.3g over every 7th epoch\n",
              h_both.back(), h_mag.back(), max_from(h_both, i3500), max_from(h_mag, i3500), worst_relative);
}

}  // namespace
}  // namespace pntfuse::e2e
