// fogm: stationarity, autocorrelation e^{−|Δt|/τ}, exact discretization, configuration.
#include <pntfuse/value_calls.hpp>
#include "test_util.hpp"

#include <pntfuse/discretize.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace pntfuse::inertial {
namespace {

std::string fogm_error_key(const std::string& yaml) {
  try {
    test::make_fogm(yaml);
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "<no error>";
}

TEST(Fogm, StationaryVarianceStaysSigmaSquared) {
  const auto block = test::make_fogm("sigma: 10.0\ntau: 600\n");
  EXPECT_EQ(block->state_names(), std::vector<std::string>{"value"});
  Eigen::MatrixXd P = block->initial_covariance();
  EXPECT_DOUBLE_EQ(P(0, 0), 100.0);
  for (int k = 0; k < 5000; ++k) {
    const DiscreteDynamics d = dynamics_of(*block, NavSolution{}, k * 1.0, k + 1.0, false);
    P = d.Phi * P * d.Phi.transpose() + d.Qd;
  }
  EXPECT_NEAR(P(0, 0), 100.0, 1e-10);
}

TEST(Fogm, PowersOfPhiFollowTheExponentialAutocorrelation) {
  const auto block = test::make_fogm("sigma: 2.0\ntau: 37.0\n");
  const DiscreteDynamics d = dynamics_of(*block, NavSolution{}, 0.0, 0.5, false);
  double phi_k = 1.0;
  for (int k = 1; k <= 400; ++k) {
    phi_k *= d.Phi(0, 0);
    EXPECT_NEAR(phi_k, std::exp(-k * 0.5 / 37.0), 1e-13) << k;
  }
  // Qd = σ²(1 − e^{−2Δt/τ}) agrees with the generic Van Loan discretization of F = −1/τ, Qc = 2σ²/τ.
  const DiscreteDynamics exact = discretized(*block->continuous_model(NavSolution{}), 0.5, false);
  EXPECT_NEAR(d.Qd(0, 0), 4.0 * (1.0 - std::exp(-1.0 / 37.0)), 1e-15);
  EXPECT_NEAR(d.Qd(0, 0), exact.Qd(0, 0), 1e-13 * d.Qd(0, 0));
  EXPECT_NEAR(d.Phi(0, 0), exact.Phi(0, 0), 1e-15);
}

TEST(Fogm, SimulatedSequenceHasTheModelAutocorrelation) {
  const double tau = 20.0, dt = 1.0;
  const auto block = test::make_fogm("sigma: 3.0\ntau: 20\n");
  const DiscreteDynamics d = dynamics_of(*block, NavSolution{}, 0.0, dt, false);
  const double phi = d.Phi(0, 0), q = std::sqrt(d.Qd(0, 0));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  const int N = 200000;
  std::vector<double> x(N);
  x[0] = 3.0 * n01(rng);
  for (int k = 1; k < N; ++k) x[k] = phi * x[k - 1] + q * n01(rng);
  double mean = 0.0;
  for (double v : x) mean += v / N;
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean) / N;
  // Bartlett: var(ρ̂_k) ≈ (1/N)(1 + φ²)/(1 − φ²) for an AR(1) (upper bound over lags).
  const double se = std::sqrt((1.0 + phi * phi) / (1.0 - phi * phi) / N);
  EXPECT_NEAR(std::sqrt(var), 3.0, 4.0 * 3.0 * se);
  for (int lag : {1, 5, 20, 60}) {
    double c = 0.0;
    for (int k = 0; k + lag < N; ++k) c += (x[k] - mean) * (x[k + lag] - mean);
    const double rho = c / (N * var);
    std::printf("[fogm] lag %2d: sample autocorrelation %.4f, model %.4f (±%.4f)\n", lag, rho,
                std::exp(-lag * dt / tau), se);
    EXPECT_NEAR(rho, std::exp(-lag * dt / tau), 4.0 * se) << lag;
  }
}

TEST(Fogm, VectorProcessAndSplits) {
  const auto block = test::make_fogm("sigma: [1, 2, 3]\ntau: 100\ninitial_sigma: 0.5\n");
  EXPECT_EQ(block->state_names(), (std::vector<std::string>{"value_0", "value_1", "value_2"}));
  EXPECT_EQ(block->initial_covariance().diagonal(), Eigen::Vector3d::Constant(0.25));
  const auto terms = block->initial_covariance_terms();
  ASSERT_EQ(terms.size(), 1u);
  EXPECT_EQ(terms[0].source, "initial");
  const DiscreteDynamics d = dynamics_of(*block, NavSolution{}, 0.0, 10.0, true);
  ASSERT_EQ(d.Qd_terms.size(), 1u);
  EXPECT_EQ(d.Qd_terms[0].source, "drive");
  EXPECT_EQ(d.Qd_terms[0].Q, d.Qd);
  EXPECT_NEAR(d.Qd(2, 2), 9.0 * (1.0 - std::exp(-0.2)), 1e-14);
  EXPECT_EQ(block->continuous_model(NavSolution{})->noise[0].source, "drive");
  EXPECT_EQ(test::make_fogm("sigma: 1\ntau: 5\ndimension: 4\n")->state_names().size(), 4u);
  EXPECT_EQ(test::make_fogm("sigma: 1\ntau: [5, 6]\n")->state_names().size(), 2u);
}

TEST(Fogm, RejectsBadInputNamingTheKey) {
  EXPECT_EQ(fogm_error_key("sigma: -1\ntau: 10\n"), "sigma");
  EXPECT_EQ(fogm_error_key("sigma: 1\ntau: 0\n"), "tau");
  EXPECT_EQ(fogm_error_key("sigma: 1\ntau: [10, -1]\n"), "tau");
  EXPECT_EQ(fogm_error_key("sigma: [1, 2]\ntau: [1, 2, 3]\n"), "tau");
  EXPECT_EQ(fogm_error_key("sigma: 1\ntau: 1\ndimension: 0\n"), "dimension");
  EXPECT_EQ(fogm_error_key("sigma: 1\ntau: 1\ndimension: 2\ninitial_sigma: [1, 2, 3]\n"),
            "initial_sigma");
  EXPECT_EQ(fogm_error_key("tau: 1\n"), "sigma");
}

}  // namespace
}  // namespace pntfuse::inertial
