// The conformance kit on the built-in state blocks.
#include <pntfuse/value_calls.hpp>
#include "common.hpp"

#include <fogm.hpp>
#include <pinson15_ned.hpp>

#include <gtest/gtest.h>

namespace kit = pntfuse::testing;

TEST(Pinson15NedConformance, DynamicsNoiseAndInitialCovariance) {
  const auto ins = kit::reference_inertial_block();
  kit::BlockChecks checks;
  checks.references = conformance::flight_points();
  kit::check_state_block(*ins, checks);
  checks.dt_s = 10.0;  // long step: Φ far from I + FΔt
  kit::check_state_block(*ins, checks);
  EXPECT_EQ(ins->state_names().front(), "pos_n");
  EXPECT_EQ(ins->state_names().back(), "gyro_bias_z");
}

TEST(Pinson15NedConformance, RejectsBadConfiguration) {
  kit::expect_config_rejected<pntfuse::inertial::Pinson15Ned>({
      {"imu: hg0000", "imu"},
      {"{}", "imu"},
      {"imu: hg1700\ninitial_sigma: {tilt: [1.0e-3, -1.0e-3, 0]}", "initial_sigma.tilt"},
      {"imu: hg1700\ninitial_sigma: {position: [1, 2]}", "initial_sigma.position"},
      {"imu: {accel_random_walk_sigma: 1.0e-3, gyro_random_walk_sigma: 1.0e-5,\n"
       "      accel_bias_sigma: 1.0e-3, accel_bias_tau: 0, gyro_bias_sigma: 1.0e-6,\n"
       "      gyro_bias_tau: 3600}",
       "imu.accel_bias_tau"},
      {"imu: {accel_random_walk_sigma: 1.0e-3, accel_bias_sigma: 1.0e-3, accel_bias_tau: 3600,\n"
       "      gyro_bias_sigma: 1.0e-6, gyro_bias_tau: 3600}",
       "imu.gyro_random_walk_sigma"},
  });
}

TEST(FogmConformance, ScalarAndVector) {
  kit::BlockChecks checks;
  checks.references = conformance::flight_points();
  for (const char* yaml : {"sigma: 10.0\ntau: 600", "sigma: [1, 2, 0.5]\ntau: [10, 100, 1000]",
                           "sigma: 3\ntau: 0.5\ninitial_sigma: 0"}) {
    SCOPED_TRACE(yaml);
    const auto block = kit::make_configured<pntfuse::inertial::Fogm>(yaml, "bias");
    kit::check_state_block(*block, checks);
  }
  // Closed form for the scalar case (Gelb, "Applied Optimal Estimation", §4.6): over Δt,
  // Φ = e^{−Δt/τ}, Qd = σ² (1 − e^{−2Δt/τ}).
  const auto block = kit::make_configured<pntfuse::inertial::Fogm>("sigma: 10.0\ntau: 600", "bias");
  const auto dyn = dynamics_of(*block, checks.references[0], 0.0, 30.0, false);
  EXPECT_NEAR(dyn.Phi(0, 0), std::exp(-30.0 / 600.0), 1e-12);
  EXPECT_NEAR(dyn.Qd(0, 0), 100.0 * (1.0 - std::exp(-60.0 / 600.0)), 1e-9);
  EXPECT_EQ(block->state_names(), std::vector<std::string>{"value"});
}

TEST(FogmConformance, RejectsBadConfiguration) {
  kit::expect_config_rejected<pntfuse::inertial::Fogm>({
      {"sigma: -1\ntau: 600", "sigma"},
      {"sigma: 1\ntau: 0", "tau"},
      {"sigma: 1", "tau"},
      {"tau: 60", "sigma"},
      {"sigma: [1, 2]\ntau: [1, 2, 3]", "tau"},
      {"dimension: 0\nsigma: 1\ntau: 1", "dimension"},
  });
}
