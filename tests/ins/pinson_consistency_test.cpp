// The mechanization's error dynamics against the pinson15_ned block (an independent model):
// a small initial error, mechanized with an error-free IMU along a dynamic trajectory, must
// evolve as the block's Φ chain predicts, δx(t_k+1) = Φ_k δx(t_k) with Φ_k about the truth at
// mid-interval; and perturbed_state must produce exactly the requested initial error.
#include <pntfuse/value_calls.hpp>
#include "analytic_motion.hpp"

#include <pinson15_ned.hpp>
#include <pntfuse/config.hpp>
#include <pntfuse/runtime/ins_run.hpp>

#include <gtest/gtest.h>

#include <iostream>

using namespace pntfuse;
using namespace pntfuse::runtime;

namespace {

void configure(inertial::Pinson15Ned& block) {
  block.configure(parse_config("imu: {accel_random_walk_sigma: 0, gyro_random_walk_sigma: 0,\n"
                               "      accel_bias_sigma: 1.0e-3, accel_bias_tau: 300,\n"
                               "      gyro_bias_sigma: 1.0e-6, gyro_bias_tau: 600}\n",
                               "ins_test.yaml"));
}

// Error-free IMU with the block's correlation times (the INS decays its bias estimates).
ImuErrorModel noiseless(ImuErrorModel m) {
  m.accel_random_walk_sigma.setZero();
  m.gyro_random_walk_sigma.setZero();
  m.accel_bias_sigma.setZero();
  m.gyro_bias_sigma.setZero();
  return m;
}

}  // namespace

TEST(PinsonConsistency, PerturbedStateHasTheRequestedError) {
  inertial::Pinson15Ned block;
  configure(block);
  const test::AnalyticMotion motion = test::figure_eight();
  InertialState truth;
  truth.nav = motion.at(37.0);
  truth.accel_bias = Eigen::Vector3d(1e-3, -2e-3, 5e-4);
  truth.gyro_bias = Eigen::Vector3d(1e-6, 2e-6, -1e-6);
  Eigen::VectorXd dx(15);
  dx << 3.0, -2.0, 1.5, 0.1, -0.05, 0.02, 2e-4, -1e-4, 5e-4, 1e-4, 2e-4, -3e-4, 1e-7, -2e-7, 3e-7;
  const Eigen::VectorXd got = block.error_state(perturbed_state(block, truth, dx), truth);
  // Second order in the error: position 3 m / 6.4e6 m, tilt 5e-4 rad.
  EXPECT_LT((got - dx).cwiseAbs().maxCoeff(), 1e-5) << (got - dx).transpose();
}

TEST(PinsonConsistency, MechanizedErrorsFollowThePinsonTransitionMatrix) {
  inertial::Pinson15Ned block;
  configure(block);
  const test::AnalyticMotion motion = test::figure_eight();
  const double duration_s = 60.0;
  // 50 Hz IMU, lighter under the sanitizers. The discrete algorithm's error dynamics differ from
  // the continuous Pinson model by O(τ²): worst 3.7e-4 at 100 Hz, 1.3e-3 at 50 Hz, 9e-3 at 20 Hz.
  const IdealImu imu([&](double t) { return motion.kinematics(t); }, 0.0, duration_s, 50.0);
  // One error source at a time, sized so that second-order terms stay ~1e-3 of the first.
  const double scale[15] = {5, 5, 5, 0.05, 0.05, 0.05, 1e-4, 1e-4, 1e-4,
                            1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6};
  double worst = 0.0;
  for (int j = 0; j < 15; ++j) {
    Rng rng(1);
    InsRun run(imu, noiseless(block.imu_model()), rng);
    const InertialState truth0 = run.truth_state(motion.at(0.0));
    Eigen::VectorXd dx0 = Eigen::VectorXd::Zero(15);
    dx0[j] = scale[j];
    InertialState est = perturbed_state(block, truth0, dx0);
    Eigen::VectorXd predicted = dx0;
    for (int k = 0; k < static_cast<int>(duration_s); ++k) {
      const DiscreteDynamics dyn = dynamics_of(block, motion.at(k + 0.5), k, k + 1.0, false);
      predicted = dyn.Phi * predicted;
      est = run.advance(est, k + 1.0);
    }
    const Eigen::VectorXd actual = block.error_state(est, run.truth_state(motion.at(duration_s)));
    // Compare each state group relative to the size that group reaches (measured worst at 50 Hz: see the report line).
    for (int g = 0; g < 5; ++g) {
      const double size = predicted.segment(3 * g, 3).norm();
      if (size == 0.0) continue;
      const double rel = (actual - predicted).segment(3 * g, 3).norm() / size;
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 5e-3) << "error source " << j << ", state group " << g << ": predicted "
                           << predicted.segment(3 * g, 3).transpose() << ", mechanized "
                           << actual.segment(3 * g, 3).transpose();
    }
  }
  std::cout << "[Pinson vs mechanization, 60 s figure-eight, 15 error sources] worst relative "
               "discrepancy per state group "
            << worst << "\n";
}
