// The error budget on its own thread (budget_pipeline.hpp) against the same calls on one thread:
// the same variances bit for bit over more epochs than the ring holds, with epochs without
// operations and operations after the last epoch; a failure on the worker reaches the filter's
// thread; abandoning a pipeline does not hang.
#include "budget_pipeline.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

using namespace pntfuse;
using namespace pntfuse::runtime;

namespace {

constexpr int kStates = 6;

Eigen::MatrixXd random_psd(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(kStates, kStates);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  return scale * A * A.transpose();
}

std::vector<NoiseTerm> initial_terms(std::mt19937_64& rng) {
  Eigen::MatrixXd P0 = Eigen::MatrixXd::Zero(kStates, kStates);
  P0.topLeftCorner(2, 2) = random_psd(rng, 1.0).topLeftCorner(2, 2);
  return {{"a.initial", P0}, {"b.initial", random_psd(rng, 0.5)}};
}

// One epoch of random operations: a propagation with two noise terms and 0..2 updates.
struct Epoch {
  DiscreteDynamics dynamics;
  std::vector<std::pair<MeasurementModel, UpdateResult>> updates;
};

std::vector<Epoch> random_epochs(int count, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  std::vector<Epoch> epochs(static_cast<std::size_t>(count));
  for (Epoch& e : epochs) {
    e.dynamics.Phi = Eigen::MatrixXd::Identity(kStates, kStates) + 0.05 * random_psd(rng, 1.0);
    e.dynamics.Qd_terms = {{"a.drive", random_psd(rng, 1e-3)}, {"b.drive", random_psd(rng, 1e-4)}};
    const int updates = static_cast<int>(rng() % 3);
    for (int u = 0; u < updates; ++u) {
      MeasurementModel model;
      model.H = Eigen::MatrixXd::NullaryExpr(2, kStates, [&] { return g(rng); });
      model.R = Eigen::MatrixXd::Identity(2, 2);
      UpdateResult result;
      result.K = 0.1 * Eigen::MatrixXd::NullaryExpr(kStates, 2, [&] { return g(rng); });
      e.updates.emplace_back(model, result);
    }
  }
  return epochs;
}

TEST(BudgetPipeline, SameVariancesAsOneThreadBitForBit) {
  std::mt19937_64 rng(3);
  const std::vector<NoiseTerm> initial = initial_terms(rng);
  const std::vector<Epoch> epochs = random_epochs(100, rng);  // > the ring's 32 records
  const std::vector<std::string> sensors{"s0", "s1"};

  ErrorBudget direct(initial, sensors);
  std::vector<std::vector<Eigen::VectorXd>> expected;
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    direct.propagate(epochs[k].dynamics);
    for (std::size_t u = 0; u < epochs[k].updates.size(); ++u)
      direct.update(u, epochs[k].updates[u].first, epochs[k].updates[u].second);
    if (k % 7 == 3) continue;  // no epoch recorded here: the next record carries two cycles
    expected.emplace_back();
    for (std::size_t s = 0; s < direct.num_sources(); ++s) expected.back().push_back(direct.variance(s));
  }

  ErrorBudget threaded(initial, sensors);
  std::vector<std::vector<Eigen::VectorXd>> recorded;
  {
    BudgetPipeline pipeline(threaded, [&](Eigen::Index row) {
      ASSERT_EQ(static_cast<std::size_t>(row), recorded.size());
      recorded.emplace_back();
      for (std::size_t s = 0; s < threaded.num_sources(); ++s) recorded.back().push_back(threaded.variance(s));
    });
    Eigen::Index row = 0;
    for (std::size_t k = 0; k < epochs.size(); ++k) {
      pipeline.propagate(epochs[k].dynamics);
      for (std::size_t u = 0; u < epochs[k].updates.size(); ++u)
        pipeline.update(u, epochs[k].updates[u].first, epochs[k].updates[u].second);
      if (k % 7 == 3) continue;
      pipeline.epoch(row++);
    }
    pipeline.epoch(row++);  // an epoch with no operation: the variances as they are
    expected.push_back(expected.back());
    pipeline.finish();
  }
  ASSERT_EQ(recorded.size(), expected.size());
  for (std::size_t r = 0; r < expected.size(); ++r)
    for (std::size_t s = 0; s < expected[r].size(); ++s)
      ASSERT_EQ(recorded[r][s], expected[r][s]) << "row " << r << " source " << s;
}

TEST(BudgetPipeline, AWorkerFailureReachesTheFilterThread) {
  std::mt19937_64 rng(5);
  ErrorBudget budget(initial_terms(rng), {"s0"});
  BudgetPipeline pipeline(budget, [](Eigen::Index) {});
  const std::vector<Epoch> epochs = random_epochs(1, rng);
  MeasurementModel model;
  model.H = Eigen::MatrixXd::Ones(1, kStates);
  model.R = Eigen::MatrixXd::Identity(1, 1);
  UpdateResult result;
  result.K = Eigen::MatrixXd::Ones(kStates, 1);
  pipeline.propagate(epochs[0].dynamics);
  pipeline.update(7, model, result);  // no sensor 7: ErrorBudget::update throws on the worker
  pipeline.epoch(0);
  EXPECT_THROW(
      {
        for (Eigen::Index row = 1; row < 1000; ++row) {  // rethrown by a later call or by finish()
          pipeline.propagate(epochs[0].dynamics);
          pipeline.epoch(row);
        }
        pipeline.finish();
      },
      std::out_of_range);
}

TEST(BudgetPipeline, AbandonedWithRecordsQueuedDoesNotHang) {
  std::mt19937_64 rng(9);
  ErrorBudget budget(initial_terms(rng), {"s0"});
  const std::vector<Epoch> epochs = random_epochs(40, rng);
  {
    BudgetPipeline pipeline(budget, [](Eigen::Index) {});
    for (std::size_t k = 0; k < 20; ++k) {
      pipeline.propagate(epochs[k].dynamics);
      pipeline.epoch(static_cast<Eigen::Index>(k));
    }
  }  // destroyed without finish(), as after an error on the filter's thread
  SUCCEED();
}

}  // namespace
