// The SDK's measurement-processor helpers: state lookup by name with errors on the right key,
// gather/scatter, offset_position as the inverse of ned_offset_m, SO(3) Jacobians.
#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>
#include <pntfuse/sensor_helpers.hpp>

#include <gtest/gtest.h>

namespace {

using namespace pntfuse;

PluginContext context() {
  PluginContext c;
  c.blocks.push_back({"bias", "fogm", {"value"}, false});
  c.blocks.push_back({"ins", "pinson15_ned",
                      {"pos_n", "pos_e", "pos_d", "vel_n", "vel_e", "vel_d", "tilt_n", "tilt_e", "tilt_d"},
                      true});
  return c;
}

std::string key_of_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "";
}

TEST(SensorHelpers, ResolveInsBlockFindsTheInertialBlockAndItsStates) {
  const InsStates s = resolve_ins_block(parse_config("{}"), context(), kPosition | kVelocity | kTilt);
  EXPECT_EQ(s.label, "ins");
  EXPECT_EQ(s.size, 9);
  EXPECT_EQ(s.vel, (Index3{3, 4, 5}));
  EXPECT_FALSE(s.has_gyro_bias());
  EXPECT_EQ(key_of_error([] { resolve_ins_block(parse_config("ins_block: nope"), context(), kPosition); }),
            "ins_block");
  EXPECT_EQ(key_of_error([] { resolve_ins_block(parse_config("ins_block: bias"), context(), kPosition); }),
            "ins_block");
  PluginContext two = context();
  two.blocks.push_back({"ins2", "pinson15_ned", {"pos_n"}, true});
  EXPECT_EQ(key_of_error([&] { resolve_ins_block(parse_config("{}"), two, 0); }), "ins_block");
}

TEST(SensorHelpers, ResolveNamedBlockAndGatherScatter) {
  const NamedState b = resolve_named_block(parse_config("bias_block: bias"), "bias_block", context(), "value");
  EXPECT_EQ(b.label, "bias");
  EXPECT_EQ(b.block_size, 1);
  EXPECT_EQ(b.index, 0);
  EXPECT_EQ(key_of_error([] { resolve_named_block(parse_config("bias_block: ins"), "bias_block", context(), "value"); }),
            "bias_block");
  Eigen::VectorXd x(4);
  x << 1, 2, 3, 4;
  EXPECT_EQ(gather(x, {3, -1, 0}), Eigen::Vector3d(4, 0, 1));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(1, 4);
  scatter_columns(H, 0, {3, -1, 0}, Eigen::RowVector3d(5, 6, 7));
  EXPECT_EQ(H, (Eigen::MatrixXd(1, 4) << 7, 0, 0, 5).finished());
}

TEST(SensorHelpers, OffsetPositionInvertsNedOffset) {
  NavSolution origin;
  origin.lat_rad = 0.7;
  origin.lon_rad = -1.4;
  origin.alt_m = 350.0;
  const Eigen::Vector3d d(120.0, -80.0, 15.0);
  const earth::Geodetic p = earth::offset_position(origin, d);
  EXPECT_LT((earth::ned_offset_m(origin.lat_rad, origin.lon_rad, origin.alt_m, p.lat_rad, p.lon_rad, p.alt_m) - d)
                .norm(),
            1e-9);
}

TEST(SensorHelpers, RotationJacobiansMatchCentralDifferences) {
  const Eigen::Vector3d psi(0.3, -0.2, 0.5), a(1.0, 2.0, -0.5);
  Eigen::Matrix3d numeric, numeric_t;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step(j) = 1e-6;
    numeric.col(j) = (exp_so3(psi + step) * a - exp_so3(psi - step) * a) / 2e-6;
    numeric_t.col(j) = (exp_so3(psi + step).transpose() * a - exp_so3(psi - step).transpose() * a) / 2e-6;
  }
  EXPECT_LT((d_rotate_d_psi(psi, a) - numeric).norm(), 1e-8);
  EXPECT_LT((d_rotate_transposed_d_psi(psi, a) - numeric_t).norm(), 1e-8);
  EXPECT_LT((so3_left_jacobian(Eigen::Vector3d::Zero()) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

}  // namespace
