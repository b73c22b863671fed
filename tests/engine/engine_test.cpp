// FusionEngine: joint state assembly, joint dynamics and noise split, H routing, size checks
// and translation of plugin exceptions.
#include <pntfuse/runtime/engine.hpp>

#include "ekf.hpp"
#include "toy_models.hpp"
#include "ukf.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

namespace pntfuse {
namespace {

using runtime::FusionEngine;
using runtime::PluginCallError;

// Blocks in scenario order: a (1-D constant velocity, 2 states), b (random walk, 1 state),
// c (generic, 3 states with a correlated P0 and two Qd terms).
struct Fixture {
  std::shared_ptr<toy::ConstantVelocityBlock> a =
      toy::make<toy::ConstantVelocityBlock>("a", 1, 2.0, 1.0,
                                            std::vector<std::pair<std::string, double>>{{"accel", 0.3}, {"jitter", 0.05}});
  std::shared_ptr<toy::RandomWalkBlock> b = toy::make<toy::RandomWalkBlock>("b", 3.0, 0.2);
  std::shared_ptr<toy::GenericBlock> c = toy::make<toy::GenericBlock>("c");

  Fixture() {
    c->names = {"s0", "s1", "s2"};
    c->P0.resize(3, 3);
    c->P0 << 4.0, 0.5, 0.2, 0.5, 3.0, -0.4, 0.2, -0.4, 2.0;
    c->Phi.resize(3, 3);
    c->Phi << 0.9, 0.1, 0.0, 0.0, 0.8, 0.2, 0.05, 0.0, 0.7;
    c->terms = {NoiseTerm{"t1", Eigen::Vector3d(0.1, 0.2, 0.3).asDiagonal().toDenseMatrix()},
                NoiseTerm{"t2", Eigen::MatrixXd::Constant(3, 3, 0.01)}};
  }

  std::vector<std::shared_ptr<const StateBlock>> blocks() const { return {a, b, c}; }
};

// A symmetric positive-definite N x N matrix with every entry non-zero.
Eigen::MatrixXd dense_spd(int n) {
  Eigen::MatrixXd A(n, n);
  for (int r = 0; r < n; ++r)
    for (int col = 0; col < n; ++col) A(r, col) = std::sin(1.0 + 3.0 * r + 7.0 * col);
  return A * A.transpose() + Eigen::MatrixXd::Identity(n, n);
}

TEST(FusionEngine, AssemblesJointStateInScenarioOrder) {
  Fixture f;
  FusionEngine engine(f.blocks(), {}, std::make_shared<fusion::Ekf>());
  EXPECT_EQ(engine.num_states(), 6);
  EXPECT_EQ(engine.state_names(),
            (std::vector<std::string>{"a.pos", "a.vel", "b.value", "c.s0", "c.s1", "c.s2"}));
  EXPECT_EQ(engine.block_offset(0), 0);
  EXPECT_EQ(engine.block_offset(1), 2);
  EXPECT_EQ(engine.block_offset(2), 3);
  EXPECT_EQ(engine.strategy().block_labels(), (std::vector<std::string>{"a", "b", "c"}));

  Eigen::MatrixXd P0 = Eigen::MatrixXd::Zero(6, 6);
  P0.topLeftCorner(2, 2) = Eigen::Vector2d(4.0, 1.0).asDiagonal();
  P0(2, 2) = 9.0;
  P0.bottomRightCorner(3, 3) = f.c->P0;
  EXPECT_EQ(engine.strategy().covariance(), P0);
  EXPECT_EQ(engine.strategy().estimate(), Eigen::VectorXd::Zero(6));

  const std::vector<NoiseTerm> terms = engine.initial_covariance_terms();
  ASSERT_EQ(terms.size(), 3u);
  EXPECT_EQ(terms[0].source, "a.initial");
  EXPECT_EQ(terms[1].source, "b.initial");
  EXPECT_EQ(terms[2].source, "c.initial");
  EXPECT_EQ(terms[0].Q + terms[1].Q + terms[2].Q, P0);
  EXPECT_EQ(terms[1].Q(2, 2), 9.0);
  EXPECT_EQ(terms[1].Q.cwiseAbs().sum(), 9.0);
}

TEST(FusionEngine, JointDynamicsAreBlockDiagonalWithNamedNoiseTerms) {
  Fixture f;
  FusionEngine engine(f.blocks(), {}, std::make_shared<fusion::Ekf>());
  const double dt = 2.0;
  for (const bool split : {true, false, true}) {
    const DiscreteDynamics& joint = engine.propagate(NavSolution{}, 10.0, 10.0 + dt, split);
    Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(6, 6);
    Phi.topLeftCorner(2, 2) << 1.0, dt, 0.0, 1.0;
    Phi(2, 2) = 1.0;
    Phi.bottomRightCorner(3, 3) = f.c->Phi;
    EXPECT_EQ(joint.Phi, Phi);

    Eigen::MatrixXd Qd = Eigen::MatrixXd::Zero(6, 6);
    Qd.topLeftCorner(2, 2) << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
    Qd.topLeftCorner(2, 2) *= 0.35;
    Qd(2, 2) = 0.2 * dt;
    Qd.bottomRightCorner(3, 3) = f.c->terms[0].Q + f.c->terms[1].Q;
    EXPECT_LT((joint.Qd - Qd).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(joint.propagate, nullptr);

    if (!split) {
      EXPECT_TRUE(joint.Qd_terms.empty());
      continue;
    }
    ASSERT_EQ(joint.Qd_terms.size(), 5u);
    const std::vector<std::string> names{"a.accel", "a.jitter", "b.drift", "c.t1", "c.t2"};
    const std::vector<int> offsets{0, 0, 2, 3, 3}, sizes{2, 2, 1, 3, 3};
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(6, 6);
    for (std::size_t k = 0; k < names.size(); ++k) {
      const Eigen::MatrixXd& Q = joint.Qd_terms[k].Q;
      EXPECT_EQ(joint.Qd_terms[k].source, names[k]);
      ASSERT_EQ(Q.rows(), 6);
      ASSERT_EQ(Q.cols(), 6);
      // Zero outside its own block.
      Eigen::MatrixXd outside = Q;
      outside.block(offsets[k], offsets[k], sizes[k], sizes[k]).setZero();
      EXPECT_EQ(outside.cwiseAbs().maxCoeff(), 0.0) << names[k];
      sum += Q;
    }
    EXPECT_NEAR(joint.Qd_terms[0].Q(0, 0), 0.3 * dt * dt * dt / 3.0, 1e-15);
    EXPECT_NEAR(joint.Qd_terms[1].Q(1, 1), 0.05 * dt, 1e-15);
    EXPECT_LT((sum - joint.Qd).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(FusionEngine, JointPropagateAppliesEachBlockFunctionToItsSlice) {
  Fixture f;
  f.c->propagate = [](const Eigen::VectorXd& x) { return Eigen::VectorXd(x.array().square()); };
  FusionEngine engine(f.blocks(), {}, std::make_shared<fusion::Ekf>());
  Eigen::VectorXd x0(6);
  x0 << 1.0, -2.0, 3.0, 0.5, -1.5, 2.5;
  engine.strategy().set_estimate(x0);
  const DiscreteDynamics& joint = engine.propagate(NavSolution{}, 0.0, 1.0);
  ASSERT_NE(joint.propagate, nullptr);
  Eigen::VectorXd expected(6), y;
  expected << 1.0 - 2.0, -2.0, 3.0, 0.25, 2.25, 6.25;  // Φ_a x_a, Φ_b x_b, f_c(x_c)
  joint.propagate->evaluate(x0, y);
  EXPECT_EQ(y, expected);
  EXPECT_EQ(engine.strategy().estimate(), expected);  // the EKF used it for the mean
}

TEST(FusionEngine, RoutesColumnsOfProcessorTouchingBlocksThreeAndOne) {
  Fixture f;
  Eigen::MatrixXd H(2, 5);  // columns: c.s0 c.s1 c.s2 a.pos a.vel
  H << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0;
  Eigen::Matrix2d R;
  R << 2.0, 0.3, 0.3, 1.5;
  auto proc = toy::make<toy::LinearProcessor>("ca", std::vector<std::string>{"c", "a"}, H, R);
  FusionEngine engine(f.blocks(), {proc}, std::make_shared<fusion::Ekf>());

  const Eigen::MatrixXd P = dense_spd(6);
  Eigen::VectorXd x(6);
  x << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  engine.strategy().set_covariance(P);
  engine.strategy().set_estimate(x);

  Eigen::VectorXd expected_touched(5);
  expected_touched << 0.4, 0.5, 0.6, 0.1, 0.2;
  EXPECT_EQ(engine.touched_estimate(0), expected_touched);

  const Eigen::Vector2d z(30.0, -20.0);
  const auto update = engine.update(0, Measurement{5.0, z}, NavSolution{});
  ASSERT_NE(update, nullptr);
  EXPECT_EQ(proc->last_x_touched, expected_touched);

  // Hand-assembled joint H: joint column j <- processor column.
  Eigen::MatrixXd Hj = Eigen::MatrixXd::Zero(2, 6);
  for (int r = 0; r < 2; ++r) {
    Hj(r, 3) = H(r, 0);
    Hj(r, 4) = H(r, 1);
    Hj(r, 5) = H(r, 2);
    Hj(r, 0) = H(r, 3);
    Hj(r, 1) = H(r, 4);
    Hj(r, 2) = 0.0;
  }
  const Eigen::MatrixXd& joint_H = update->joint_model.H;
  ASSERT_EQ(joint_H.rows(), 2);
  ASSERT_EQ(joint_H.cols(), 6);
  for (int r = 0; r < 2; ++r)
    for (int col = 0; col < 6; ++col) EXPECT_EQ(joint_H(r, col), Hj(r, col)) << r << "," << col;
  ASSERT_NE(update->joint_model.h_of_x, nullptr);
  Eigen::VectorXd h_at_x;
  update->joint_model.h_of_x->evaluate(x, h_at_x);
  EXPECT_LT((h_at_x - Hj * x).norm(), 1e-14);

  // Dense textbook update with an explicit inverse, independent of the strategy's algebra.
  const Eigen::Vector2d h = H * expected_touched;
  const Eigen::Matrix2d S = Hj * P * Hj.transpose() + R;
  const Eigen::MatrixXd K = P * Hj.transpose() * S.inverse();
  const Eigen::VectorXd x_post = x + K * (z - h);
  const Eigen::MatrixXd P_post = (Eigen::MatrixXd::Identity(6, 6) - K * Hj) * P;
  EXPECT_LT((update->result.S - S).norm() / S.norm(), 1e-13);
  EXPECT_LT((update->result.K - K).norm() / K.norm(), 1e-12);
  EXPECT_LT((update->result.innovation - (z - h)).norm(), 1e-12);
  EXPECT_LT((engine.strategy().estimate() - x_post).norm() / x_post.norm(), 1e-12);
  EXPECT_LT((engine.strategy().covariance() - P_post).norm() / P.norm(), 1e-12);
}

TEST(FusionEngine, CovarianceModeUpdateLeavesEstimateUntouched) {
  Fixture f;
  auto proc = toy::make<toy::LinearProcessor>("pos", std::vector<std::string>{"a"},
                                              Eigen::MatrixXd::Identity(1, 2), Eigen::MatrixXd::Identity(1, 1));
  FusionEngine engine(f.blocks(), {proc}, std::make_shared<fusion::Ekf>());
  const auto update = engine.update(0, Measurement{0.0, {}}, NavSolution{});
  ASSERT_NE(update, nullptr);
  EXPECT_EQ(update->result.innovation.size(), 0);
  EXPECT_EQ(engine.strategy().estimate(), Eigen::VectorXd::Zero(6));
  EXPECT_NEAR(engine.strategy().covariance()(0, 0), 4.0 * 1.0 / (4.0 + 1.0), 1e-15);
  EXPECT_EQ(engine.strategy().covariance()(2, 2), 9.0);
}

void expect_call_error(const std::function<void()>& call, const std::vector<std::string>& parts) {
  try {
    call();
    ADD_FAILURE() << "no PluginCallError";
  } catch (const PluginCallError& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what() << " lacks " << part;
  }
}

TEST(FusionEngine, RejectsWrongModelSizesNamingTheProcessor) {
  Fixture f;
  auto proc = toy::make<toy::LinearProcessor>("gps", std::vector<std::string>{"c", "a"},
                                              Eigen::MatrixXd::Ones(2, 5), Eigen::MatrixXd::Identity(2, 2));
  FusionEngine engine(f.blocks(), {proc}, std::make_shared<fusion::Ekf>());
  const Measurement meas{0.0, Eigen::Vector2d(1.0, 2.0)};
  auto update = [&] { engine.update(0, meas, NavSolution{}); };
  const std::string who = "gps (measurement_processor)";

  proc->tamper = [](MeasurementModel& m) { m.H = Eigen::MatrixXd::Ones(2, 4); };
  expect_call_error(update, {who, "H is 2 x 4, expected 2 x 5"});
  proc->tamper = [](MeasurementModel& m) { m.R = Eigen::MatrixXd::Identity(3, 3); };
  expect_call_error(update, {who, "R is 3 x 3, expected 2 x 2"});
  proc->tamper = [](MeasurementModel& m) { m.R(0, 1) = 0.5; };
  expect_call_error(update, {who, "R is not symmetric"});
  proc->tamper = [](MeasurementModel& m) { m.z = Eigen::VectorXd::Ones(3); };
  expect_call_error(update, {who, "z has 3 entries"});
  proc->tamper = [](MeasurementModel& m) { m.h = Eigen::VectorXd(); };
  expect_call_error(update, {who, "h is empty"});
  proc->tamper = [](MeasurementModel& m) { m.H(1, 1) = std::nan(""); };
  expect_call_error(update, {who, "H has non-finite"});
  proc->tamper = [](MeasurementModel&) { throw std::runtime_error("map file vanished"); };
  expect_call_error(update, {"gps (measurement_processor): map file vanished"});
  // The measurement function returning the wrong size, found while the UKF evaluates it: the
  // processor is named.
  proc->tamper = nullptr;
  proc->tamper_h = [](Eigen::VectorXd& h) { h = Eigen::VectorXd::Zero(3); };
  Fixture g;
  FusionEngine ukf_engine(g.blocks(), {proc}, std::make_shared<fusion::Ukf>());
  expect_call_error([&] { ukf_engine.update(0, meas, NavSolution{}); },
                    {who, "measurement_function returned 3 entries, expected 2"});
  proc->tamper_h = [](Eigen::VectorXd&) { throw std::domain_error("off the map"); };
  expect_call_error([&] { ukf_engine.update(0, meas, NavSolution{}); }, {who + ": off the map"});
  // The strategy's state is untouched by the rejected updates.
  EXPECT_EQ(engine.strategy().estimate(), Eigen::VectorXd::Zero(6));
  EXPECT_EQ(engine.strategy().covariance()(2, 2), 9.0);
}

TEST(FusionEngine, TranslatesBlockAndStrategyFailures) {
  Fixture f;
  f.c->before_dynamics = [] { throw std::runtime_error("lookup table missing"); };
  FusionEngine engine(f.blocks(), {}, std::make_shared<fusion::Ekf>());
  expect_call_error([&] { engine.propagate(NavSolution{}, 0.0, 1.0); },
                    {"c (state_block): lookup table missing"});
  f.c->before_dynamics = nullptr;
  f.c->Phi = Eigen::MatrixXd::Identity(2, 2);
  expect_call_error([&] { engine.propagate(NavSolution{}, 0.0, 1.0); },
                    {"c (state_block): Phi is 2 x 2, expected 3 x 3"});
  f.c->Phi = Eigen::MatrixXd::Identity(3, 3);
  f.c->terms[1].Q(0, 0) = std::nan("");
  expect_call_error([&] { engine.propagate(NavSolution{}, 0.0, 1.0); },
                    {"c (state_block): Qd has non-finite entries"});

  // A numerical breakdown inside the strategy names the strategy and the processor.
  Fixture g;
  auto proc = toy::make<toy::LinearProcessor>("baro", std::vector<std::string>{"b"},
                                              Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Constant(1, 1, -100.0));
  auto ekf = toy::make<fusion::Ekf>("filter");
  FusionEngine engine2(g.blocks(), {proc}, ekf);
  expect_call_error([&] { engine2.update(0, Measurement{0.0, {}}, NavSolution{}); },
                    {"filter (fusion_strategy), update from 'baro'", "not positive semi-definite"});
}

TEST(FusionEngine, RejectsUnknownOrDuplicateBlocks) {
  Fixture f;
  auto proc = toy::make<toy::LinearProcessor>("gps", std::vector<std::string>{"a", "ins"},
                                              Eigen::MatrixXd::Ones(1, 3), Eigen::MatrixXd::Identity(1, 1));
  try {
    FusionEngine engine(f.blocks(), {proc}, std::make_shared<fusion::Ekf>());
    ADD_FAILURE() << "accepted an unknown block";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'gps' names state block 'ins', which does not exist"),
              std::string::npos)
        << e.what();
  }
  auto dup = toy::make<toy::RandomWalkBlock>("a", 1.0, 1.0);
  EXPECT_THROW(FusionEngine({f.a, dup}, {}, std::make_shared<fusion::Ekf>()), std::invalid_argument);
  f.c->P0(0, 1) = 7.0;  // not symmetric
  expect_call_error([&] { FusionEngine({f.c}, {}, std::make_shared<fusion::Ekf>()); },
                    {"c (state_block): initial covariance is not symmetric"});
}

}  // namespace
}  // namespace pntfuse
