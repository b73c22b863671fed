// Consistency on a nonlinear problem: 2-D constant-velocity target, ranges to three beacons.
// 200 Monte Carlo runs (fixed seed); at each epoch the run-averaged NEES ε̄ satisfies
// 200·ε̄ ~ χ²(200·n) for a consistent filter, so it must lie in [χ²₀.₀₂₅, χ²₀.₉₇₅](800)/200.
//
// Criterion: inside the band at >= 95% of epochs, not at every epoch. A consistent filter
// leaves a 95% band at 5% of epochs by construction (the epochs are positively correlated,
// which clusters the exits), so "every epoch" would be a criterion a correct filter fails by
// chance; what must not happen is a systematic exit. The negative control (a filter told R/4)
// shows the test bites: it is outside the band at almost every epoch.
#include <pntfuse/value_calls.hpp>
#include <pntfuse/runtime/engine.hpp>

#include "ekf.hpp"
#include "toy_models.hpp"
#include "ukf.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>

#include <Eigen/Cholesky>

#include <cstdio>

namespace pntfuse {
namespace {

constexpr int kRuns = 200;
constexpr int kEpochs = 60;
constexpr int kStates = 4;
constexpr double kDt = 1.0;
constexpr double kSigmaRange = 2.0;  // m

struct NeesResult {
  double in_band_fraction = 0.0;
  double mean_nees = 0.0;  // over all epochs and runs (expected: kStates)
  double lo = 0.0, hi = 0.0;
};

template <class Strategy>
NeesResult run_nees(double filter_sigma_range, std::uint64_t seed) {
  const std::vector<Eigen::Vector2d> beacons{{0.0, 0.0}, {400.0, 0.0}, {0.0, 400.0}};
  auto cv = toy::make<toy::ConstantVelocityBlock>("target", 2, 10.0, 1.0,
                                                  std::vector<std::pair<std::string, double>>{{"accel", 0.01}});
  auto truth_sensor = toy::make<toy::RangeProcessor>("ranges", "target", beacons, kSigmaRange);
  auto filter_sensor = toy::make<toy::RangeProcessor>("ranges", "target", beacons, filter_sigma_range);
  const DiscreteDynamics model = dynamics_of(*cv, NavSolution{}, 0.0, kDt, false);
  const Eigen::MatrixXd L_Qd = model.Qd.llt().matrixL();
  const Eigen::MatrixXd L_P0 = cv->initial_covariance().llt().matrixL();
  Eigen::VectorXd x0(kStates);
  x0 << 100.0, 150.0, 2.0, 1.0;

  std::vector<double> nees_sum(kEpochs, 0.0);
  std::normal_distribution<double> normal;
  for (int run = 0; run < kRuns; ++run) {
    Rng rng(seed + static_cast<std::uint64_t>(run));
    auto gaussian = [&] {
      Eigen::VectorXd v(kStates);
      for (int i = 0; i < kStates; ++i) v(i) = normal(rng);
      return v;
    };
    Eigen::VectorXd truth = x0 + L_P0 * gaussian();
    runtime::FusionEngine engine({cv}, {filter_sensor}, std::make_shared<Strategy>());
    engine.strategy().set_estimate(x0);
    for (int k = 0; k < kEpochs; ++k) {
      truth = model.Phi * truth + L_Qd * gaussian();
      NavSolution at;
      at.t_s = (k + 1) * kDt;
      engine.propagate(at, k * kDt, at.t_s);
      engine.update(0, *simulated_by(*truth_sensor, at, truth, rng), at);
      const Eigen::VectorXd e = engine.strategy().estimate() - truth;
      nees_sum[k] += e.dot(engine.strategy().covariance().ldlt().solve(e));
    }
  }
  const boost::math::chi_squared chi2(kRuns * kStates);
  NeesResult r;
  r.lo = boost::math::quantile(chi2, 0.025) / kRuns;
  r.hi = boost::math::quantile(chi2, 0.975) / kRuns;
  int inside = 0;
  for (double s : nees_sum) {
    const double mean = s / kRuns;
    inside += (mean >= r.lo && mean <= r.hi) ? 1 : 0;
    r.mean_nees += mean / kEpochs;
  }
  r.in_band_fraction = static_cast<double>(inside) / kEpochs;
  return r;
}

void report(const char* name, const NeesResult& r) {
  std::printf("%s: average NEES inside [%.3f, %.3f] at %.1f%% of %d epochs, overall mean %.3f (n = %d)\n",
              name, r.lo, r.hi, 100.0 * r.in_band_fraction, kEpochs, r.mean_nees, kStates);
}

TEST(Consistency, EkfNeesWithinChiSquareBandOnRangeOnlyProblem) {
  const NeesResult r = run_nees<fusion::Ekf>(kSigmaRange, 20240);
  report("ekf", r);
  EXPECT_GE(r.in_band_fraction, 0.95);
  EXPECT_NEAR(r.mean_nees, kStates, 0.1 * kStates);
}

TEST(Consistency, UkfNeesWithinChiSquareBandOnRangeOnlyProblem) {
  const NeesResult r = run_nees<fusion::Ukf>(kSigmaRange, 20240);
  report("ukf", r);
  EXPECT_GE(r.in_band_fraction, 0.95);
  EXPECT_NEAR(r.mean_nees, kStates, 0.1 * kStates);
}

TEST(Consistency, OverconfidentFilterFailsTheNeesTest) {
  const NeesResult r = run_nees<fusion::Ekf>(kSigmaRange / 2.0, 20240);  // filter assumes R/4
  report("ekf told R/4", r);
  EXPECT_LT(r.in_band_fraction, 0.2);
  EXPECT_GT(r.mean_nees, 1.5 * kStates);
}

}  // namespace
}  // namespace pntfuse
