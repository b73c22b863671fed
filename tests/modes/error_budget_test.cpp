#include <pntfuse/runtime/error_budget.hpp>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cstdio>
#include <limits>
#include <random>

using namespace pntfuse;
using namespace pntfuse::runtime;

namespace {

Eigen::MatrixXd random_psd(int n, std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = g(rng);
  return scale * A * A.transpose() / n;
}

}  // namespace

// The per-source recursions with the full filter's gains add up to the full Joseph-form
// covariance, for any gains (optimal or not), over many propagate/update cycles.
TEST(ErrorBudget, SourcesAddUpToTheFullCovariance) {
  const int n = 6;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  const std::vector<NoiseTerm> initial{{"a.initial_x", random_psd(n, rng, 1.0)},
                                       {"b.initial", random_psd(n, rng, 0.5)}};
  ErrorBudget budget(initial, {"s0", "s1"});
  Eigen::MatrixXd P = initial[0].Q + initial[1].Q;
  for (int k = 0; k < 40; ++k) {
    DiscreteDynamics dyn;
    dyn.Phi = Eigen::MatrixXd::Identity(n, n) + 0.05 * Eigen::MatrixXd::NullaryExpr(n, n, [&] { return g(rng); });
    dyn.Qd_terms = {{"a.q1", random_psd(n, rng, 0.01)}, {"b.q2", random_psd(n, rng, 0.02)}};
    dyn.Qd = dyn.Qd_terms[0].Q + dyn.Qd_terms[1].Q;
    P = dyn.Phi * P * dyn.Phi.transpose() + dyn.Qd;
    budget.propagate(dyn);
    for (std::size_t sensor = 0; sensor < 2; ++sensor) {
      MeasurementModel model;
      model.H = Eigen::MatrixXd::NullaryExpr(2, n, [&] { return g(rng); });
      model.R = random_psd(2, rng, 0.3) + 0.1 * Eigen::MatrixXd::Identity(2, 2);
      UpdateResult result;
      const Eigen::MatrixXd S = model.H * P * model.H.transpose() + model.R;
      result.K = P * model.H.transpose() * S.inverse();
      const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) - result.K * model.H;
      P = A * P * A.transpose() + result.K * model.R * result.K.transpose();
      budget.update(sensor, model, result);
    }
  }
  ASSERT_EQ(budget.num_sources(), 6u);  // 2 initial, 2 sensors, 2 process
  EXPECT_EQ(budget.source_names()[2], "s0.noise");
  EXPECT_EQ(budget.source_names()[4], "a.q1");
  const Eigen::MatrixXd sum = budget.total();
  EXPECT_LT((sum - P).norm(), 1e-9 * P.norm());
  // Every contribution is itself a covariance: non-negative variances.
  for (std::size_t s = 0; s < budget.num_sources(); ++s)
    EXPECT_GE(budget.covariance(s).diagonal().minCoeff(), -1e-12) << budget.source_names()[s];
}

namespace {

// Covariance touching only `rows` (a random positive semi-definite block there).
Eigen::MatrixXd block_psd(int n, const std::vector<int>& rows, std::mt19937_64& rng, double scale) {
  const Eigen::MatrixXd B = random_psd(static_cast<int>(rows.size()), rng, scale);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t a = 0; a < rows.size(); ++a)
    for (std::size_t b = 0; b < rows.size(); ++b) P(rows[a], rows[b]) = B(a, b);
  return P;
}

std::vector<int> range(int first, int count) {
  std::vector<int> r;
  for (int i = 0; i < count; ++i) r.push_back(first + i);
  return r;
}

// The reference recursion runs in extended precision where the platform has it: a plain double
// recursion of a source that the updates shrink by orders of magnitude (here the map bias'
// initial term, 100 → 1e-9) keeps rounding errors of its earlier size and is itself off by
// ~1e-11 relative, where the budget's factored form is within ~1e-13.
using Reference = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
constexpr bool kExtendedReference = std::numeric_limits<long double>::digits > 53;

double relative_difference(const Eigen::MatrixXd& A, const Reference& B) {
  const long double scale = B.cwiseAbs().maxCoeff();
  const long double diff = (A.cast<long double>() - B).cwiseAbs().maxCoeff();
  return static_cast<double>(scale > 0.0L ? diff / scale : diff);
}

}  // namespace

// The batched, deferred evaluation (one product over all sources per flush, updates accumulated
// until the next read or propagate, initial terms kept factored) against the plain per-source
// Joseph recursion, on a 16-state problem: several updates per cycle (three-axis and scalar,
// optimal and suboptimal gains), cycles without an update, propagations without a Qd term for
// some sources, a process-noise source that first appears mid-run, reads between updates and
// propagations that follow updates without a read in between.
TEST(ErrorBudget, BatchedDeferredEvaluationEqualsThePerSourceRecursion) {
  const double tolerance = kExtendedReference ? 1e-12 : 1e-10;
  const int n = 16;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  auto random = [&](int rows, int cols, double scale) {
    return Eigen::MatrixXd(scale * Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return g(rng); }));
  };
  // Factored (3-row and 1-row support) and full (9 rows, more than half the state) initial terms.
  const std::vector<NoiseTerm> initial{{"ins.initial_position", block_psd(n, range(0, 3), rng, 4.0)},
                                       {"ins.initial_velocity", block_psd(n, range(3, 3), rng, 0.1)},
                                       {"ins.initial_rest", block_psd(n, range(6, 9), rng, 0.01)},
                                       {"map_bias.initial", block_psd(n, {15}, rng, 100.0)}};
  const std::vector<std::string> sensors{"gps", "baro", "magnetometer", "lidar"};
  const std::vector<int> sensor_rows{3, 1, 1, 3};
  ErrorBudget budget(initial, sensors);

  // Reference: one plain recursion per source, named and ordered as the budget must name them.
  std::vector<std::string> names;
  std::vector<Reference> reference;
  for (const NoiseTerm& t : initial) {
    names.push_back(t.source);
    reference.push_back(t.Q.cast<long double>());
  }
  for (const std::string& s : sensors) {
    names.push_back(s + ".noise");
    reference.push_back(Reference::Zero(n, n));
  }
  auto reference_index = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return i;
    names.push_back(name);
    reference.push_back(Reference::Zero(n, n));
    return names.size() - 1;
  };
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);  // the filter's covariance (its gains)
  Reference P_reference = Reference::Zero(n, n);
  for (const NoiseTerm& t : initial) {
    P += t.Q;
    P_reference += t.Q.cast<long double>();
  }

  double worst = 0.0;
  int reads = 0;
  auto compare = [&] {
    ASSERT_EQ(budget.num_sources(), names.size());
    EXPECT_EQ(budget.source_names(), names);
    for (std::size_t s = 0; s < names.size(); ++s) {
      // The variances first: for a factored source they come from F C Fᵀ without forming it.
      const Eigen::VectorXd variance = budget.variance(s);
      const Eigen::VectorXd expected = reference[s].diagonal().cast<double>();
      EXPECT_LE((variance - expected).cwiseAbs().maxCoeff(),
                tolerance * std::max(1e-300, reference[s].cast<double>().cwiseAbs().maxCoeff()))
          << names[s];
      const double d = relative_difference(budget.covariance(s), reference[s]);
      worst = std::max(worst, d);
      EXPECT_LT(d, tolerance) << names[s];
    }
    EXPECT_LT(relative_difference(budget.total(), P_reference), tolerance);
    ++reads;
  };

  for (int k = 0; k < 60; ++k) {
    DiscreteDynamics dyn;
    dyn.Phi = Eigen::MatrixXd::Identity(n, n) + random(n, n, 0.05);
    dyn.Qd_terms.push_back({"ins.velocity_random_walk", block_psd(n, range(3, 12), rng, 1e-3)});
    if (k % 7 != 3) dyn.Qd_terms.push_back({"ins.angle_random_walk", block_psd(n, range(6, 3), rng, 1e-4)});
    if (k % 4 != 1) dyn.Qd_terms.push_back({"map_bias.drive", block_psd(n, {15}, rng, 0.5)});
    if (k >= 10) dyn.Qd_terms.push_back({"late.drive", random_psd(n, rng, 1e-5)});
    dyn.Qd = Eigen::MatrixXd::Zero(n, n);
    for (const NoiseTerm& t : dyn.Qd_terms) dyn.Qd += t.Q;

    P = dyn.Phi * P * dyn.Phi.transpose() + dyn.Qd;
    const Reference Phi = dyn.Phi.cast<long double>();
    P_reference = Phi * P_reference * Phi.transpose() + dyn.Qd.cast<long double>();
    for (Reference& Ps : reference) Ps = Phi * Ps * Phi.transpose();
    for (const NoiseTerm& t : dyn.Qd_terms) reference[reference_index(t.source)] += t.Q.cast<long double>();
    budget.propagate(dyn);

    if (k % 5 != 4) {  // every fifth cycle has no update
      for (std::size_t j = 0; j < sensors.size(); ++j) {
        if (j == 0 && k >= 30) continue;  // GPS outage
        const int m = sensor_rows[j];
        MeasurementModel model;
        model.H = random(m, n, 1.0);
        model.R = random_psd(m, rng, 0.3) + 0.1 * Eigen::MatrixXd::Identity(m, m);
        UpdateResult result;
        const Eigen::MatrixXd S = model.H * P * model.H.transpose() + model.R;
        result.K = P * model.H.transpose() * S.inverse();
        if (j == 2) result.K *= 0.7;  // any gain, not only the optimal one
        const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) - result.K * model.H;
        P = A * P * A.transpose() + result.K * model.R * result.K.transpose();
        const Reference K = result.K.cast<long double>();
        const Reference A_reference = Reference::Identity(n, n) - K * model.H.cast<long double>();
        const Reference KRK = K * model.R.cast<long double>() * K.transpose();
        P_reference = A_reference * P_reference * A_reference.transpose() + KRK;
        for (Reference& Ps : reference) Ps = A_reference * Ps * A_reference.transpose();
        reference[initial.size() + j] += KRK;
        budget.update(j, model, result);
        if (k % 6 == 1 && j == 1) compare();  // a read between two updates of one cycle
      }
    }
    if (k % 3 == 0) compare();  // otherwise the next propagate applies the pending updates
  }
  compare();
  EXPECT_GT(reads, 20);
  std::printf("[error budget] batched/deferred vs per-source recursion: worst relative difference %.3g "
              "over %d reads\n", worst, reads);
}
