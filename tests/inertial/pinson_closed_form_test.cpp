// Unaided INS error propagation on a stationary reference against the textbook closed forms
// (Titterton & Weston 2nd ed. §12.4.2, Table 12.1; Groves 2nd ed. §14.2.6), and what follows
// later: the unstable vertical channel and the Schuler period.
//
// Reference: 45° N, h = 0, at rest, level, heading north (C_b^n = I, so body x/y = north/east),
// f^n = −g. P0 holds a single error source, no process noise, Φ from generate_dynamics at
// Δt = 1 s. Each source is chosen so that it drives the north channel only: a north accelerometer
// bias, an east gyro bias, an east tilt, a north velocity error. The north channel's Schuler
// frequency is ω_s = √(g/ρ_N) with ρ_N = R_N + h (the north error rate couples to the east tilt
// through 1/ρ_N). What the single-axis closed forms ignore is Earth rate: the Coriolis term
// 2Ω sin L couples north and east (Foucault: the Schuler oscillation's plane turns at Ω sin L ≈
// 5.2e-5 rad/s, i.e. by 0.077 rad over 1500 s, a cos-factor of 0.997) and the tilt couples through
// −[ω_ie×]ψ (effects ~(Ω t)²/6 ≈ 1e-3). Both stay well inside the 2 % tolerance over 1500 s.
#include <pntfuse/value_calls.hpp>
#include "test_util.hpp"

#include <pntfuse/earth.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

namespace pntfuse::inertial {
namespace {

constexpr double kLat_rad = 45.0 * M_PI / 180.0;

NavSolution stationary_reference() {
  NavSolution ref;
  ref.lat_rad = kLat_rad;
  ref.f_ned = -earth::gravity_ned(kLat_rad, 0.0);
  return ref;
}

double g_m_s2() { return earth::gravity_ned(kLat_rad, 0.0).z(); }
double rho_n_m() { return earth::meridian_radius_m(kLat_rad); }
double schuler_rad_s() { return std::sqrt(g_m_s2() / rho_n_m()); }

// Constant biases (τ = 1e12 s), no noise; only `initial_sigma` is set.
std::unique_ptr<Pinson15Ned> noise_free_block(const std::string& initial_sigma) {
  return test::make_pinson(
      "imu: {accel_random_walk_sigma: 0, gyro_random_walk_sigma: 0, accel_bias_sigma: 0,\n"
      "      accel_bias_tau: 1e12, gyro_bias_sigma: 0, gyro_bias_tau: 1e12}\n"
      "initial_sigma: " + initial_sigma + "\n");
}

// 1σ of every state at t = 1, 2, …, steps s (Qd not added: error sources are P0 only).
std::vector<Eigen::Matrix<double, 15, 1>> propagate_sigmas(const Pinson15Ned& block, int steps) {
  const NavSolution ref = stationary_reference();
  const Matrix15d Phi = dynamics_of(block, ref, 0.0, 1.0, false).Phi;
  Matrix15d P = block.initial_covariance();
  std::vector<Eigen::Matrix<double, 15, 1>> sigma;
  for (int k = 0; k < steps; ++k) {
    P = Phi * P * Phi.transpose();
    sigma.push_back(P.diagonal().cwiseSqrt());
  }
  return sigma;
}

std::vector<double> propagate_sigma(const Pinson15Ned& block, int index, int steps) {
  std::vector<double> out;
  for (const auto& s : propagate_sigmas(block, steps)) out.push_back(s(index));
  return out;
}

// Max relative deviation from the closed form over t ≤ 1500 s where the closed form exceeds 1 m.
double max_relative_error(const std::vector<double>& sigma, const std::function<double(double)>& closed) {
  double worst = 0.0;
  for (int k = 0; k < 1500; ++k) {
    const double expected = std::abs(closed(k + 1.0));
    if (expected > 1.0) worst = std::max(worst, std::abs(sigma[k] - expected) / expected);
  }
  return worst;
}

TEST(Pinson15ClosedForm, AccelerometerBias) {
  const double b = 1e-4;  // m/s², north (body x)
  const auto block = noise_free_block("{accel_bias: [1e-4, 0, 0], gyro_bias: 0}");
  const double w = schuler_rad_s();
  const double err = max_relative_error(propagate_sigma(*block, 0, 1500), [&](double t) {
    return b / (w * w) * (1.0 - std::cos(w * t));
  });
  std::printf("[closed form] accel bias → pos_n: max relative error %.3g\n", err);
  EXPECT_LT(err, 0.02);
}

TEST(Pinson15ClosedForm, GyroBias) {
  const double eps = 1e-8;  // rad/s, east (body y)
  const auto block = noise_free_block("{accel_bias: 0, gyro_bias: [0, 1e-8, 0]}");
  const double w = schuler_rad_s();
  const double err = max_relative_error(propagate_sigma(*block, 0, 1500), [&](double t) {
    return rho_n_m() * eps * (t - std::sin(w * t) / w);
  });
  std::printf("[closed form] gyro bias → pos_n: max relative error %.3g\n", err);
  EXPECT_LT(err, 0.02);
}

TEST(Pinson15ClosedForm, InitialTilt) {
  // Horizontal error from a tilt: g ψ₀ (1 − cos ω_s t)/ω_s² = ρ_N ψ₀ (1 − cos ω_s t).
  const double psi0 = 1e-5;  // rad, about east
  const auto block = noise_free_block("{tilt: [0, 1e-5, 0], accel_bias: 0, gyro_bias: 0}");
  const double w = schuler_rad_s();
  const double err = max_relative_error(propagate_sigma(*block, 0, 1500), [&](double t) {
    return rho_n_m() * psi0 * (1.0 - std::cos(w * t));
  });
  std::printf("[closed form] initial tilt → pos_n: max relative error %.3g\n", err);
  EXPECT_LT(err, 0.02);
}

TEST(Pinson15ClosedForm, InitialVelocity) {
  const double dv0 = 0.01;  // m/s, north
  const auto block = noise_free_block("{velocity: [0.01, 0, 0], accel_bias: 0, gyro_bias: 0}");
  const double w = schuler_rad_s();
  const double err = max_relative_error(propagate_sigma(*block, 0, 1500), [&](double t) {
    return dv0 * std::sin(w * t) / w;
  });
  std::printf("[closed form] initial velocity → pos_n: max relative error %.3g\n", err);
  EXPECT_LT(err, 0.02);
}

TEST(Pinson15ClosedForm, AccelerometerBiasErrorPeaksAtHalfTheSchulerPeriod) {
  const auto block = noise_free_block("{accel_bias: [1e-4, 0, 0], gyro_bias: 0}");
  const std::vector<double> sigma = propagate_sigma(*block, 0, 4000);
  int k = 1;
  while (k + 1 < 4000 && !(sigma[k] >= sigma[k - 1] && sigma[k] >= sigma[k + 1])) ++k;
  // Parabola through the three samples around the first maximum (t = k + 1 s at index k).
  const double y0 = sigma[k - 1], y1 = sigma[k], y2 = sigma[k + 1];
  const double t_peak = (k + 1.0) + 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
  const double period_min = 2.0 * t_peak / 60.0;
  std::printf("[closed form] Schuler period from the accel-bias peak: %.3f min (peak at %.1f s)\n",
              period_min, t_peak);
  EXPECT_NEAR(period_min, 84.4, 0.01 * 84.4);
  EXPECT_NEAR(2.0 * t_peak, 2.0 * M_PI / schuler_rad_s(), 0.005 * 2.0 * M_PI / schuler_rad_s());
}

// Later behaviour, documented expectation: the vertical channel diverges. With pos_d = −δh and
// ∂g/∂h ≈ −2g/R the height error obeys δḧ = (2g/R) δh, so from an initial height error the
// 1σ grows as cosh(t/T) with T = √(R/2g) ≈ 570 s; over [2500 s, 3500 s] (t/T > 4) the measured
// e-folding time must match T within 1 %. The horizontal Schuler loop stays bounded meanwhile:
// a pure initial height error leaves the north error far below the vertical one.
TEST(Pinson15ClosedForm, VerticalChannelDivergesWithTimeConstantSqrtRover2g) {
  const auto block = noise_free_block("{position: [0, 0, 1.0], accel_bias: 0, gyro_bias: 0}");
  const std::vector<double> sigma_d = propagate_sigma(*block, 2, 3500);
  const double T_measured = 1000.0 / std::log(sigma_d[3499] / sigma_d[2499]);
  const double T_expected = std::sqrt(earth::kSemiMajorAxis_m / (2.0 * g_m_s2()));
  std::printf("[closed form] vertical channel e-folding time %.2f s (√(R/2g) = %.2f s); "
              "σ_D(3500 s) = %.3g m from 1 m\n",
              T_measured, T_expected, sigma_d[3499]);
  EXPECT_NEAR(T_measured, T_expected, 0.01 * T_expected);
  EXPECT_NEAR(T_expected, 570.0, 5.0);
  EXPECT_NEAR(sigma_d[999], std::cosh(1000.0 / T_expected), 0.01 * std::cosh(1000.0 / T_expected));
}

// Later behaviour, documented expectation: Earth-rate Coriolis couples the diverging vertical
// channel into the horizontal ones. From a north accelerometer bias the vertical error starts
// through −2Ω cos L δv_E (Foucault coupling puts a little energy into east), then grows as
// e^{t/T}; the east error is driven by δv̇_E ∋ +2Ω cos L δv_D against the Schuler restoring term,
//   δË = 2Ω cos L δḊ − ω_E² δE   ⇒   δE/δD → 2Ω cos L · T / (1 + ω_E² T²) ≈ 0.039
// once the vertical mode dominates (t ≳ 3 h); ω_E² = g/ρ_E. Both the ratio and the vertical
// e-folding time are checked within 2 %; by then the "horizontal" error is tens of km.
TEST(Pinson15ClosedForm, CoriolisCouplesTheDivergingVerticalChannelIntoEast) {
  const auto block = noise_free_block("{accel_bias: [1e-4, 0, 0], gyro_bias: 0}");
  const auto sigma = propagate_sigmas(*block, 12000);
  const double T = 1000.0 / std::log(sigma[11999](2) / sigma[10999](2));
  const double w_e2 = g_m_s2() / earth::transverse_radius_m(kLat_rad);
  const double expected = 2.0 * earth::kOmegaIe_rad_s * std::cos(kLat_rad) * T / (1.0 + w_e2 * T * T);
  const double ratio = sigma[11999](1) / sigma[11999](2);
  std::printf("[closed form] after 12000 s: σ_E/σ_D = %.4f (expected %.4f), T = %.1f s, σ_E = %.3g m\n",
              ratio, expected, T, sigma[11999](1));
  EXPECT_NEAR(ratio, expected, 0.02 * expected);
  EXPECT_NEAR(T, std::sqrt(earth::kSemiMajorAxis_m / (2.0 * g_m_s2())), 0.02 * 570.0);
  EXPECT_GT(sigma[11999](1), 1e4);
}

}  // namespace
}  // namespace pntfuse::inertial
