// The conformance kit on the built-in measurement processors, each with the HG1700 Pinson-15
// block as its INS block (sign/frame convention check through Pinson15Ned::correct).
#include "common.hpp"

#include <altitude.hpp>
#include <body_velocity.hpp>
#include <magnetic_anomaly.hpp>
#include <ned_velocity.hpp>
#include <position.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace kit = pntfuse::testing;
using pntfuse::BlockInfo;

namespace {

struct Fixture {
  std::shared_ptr<const pntfuse::StateBlock> ins = kit::reference_inertial_block();
  BlockInfo bias{"map_bias", "fogm", {"value"}, false};
  std::vector<BlockInfo> blocks{kit::block_info(*ins, "pinson15_ned"), bias};

  // Probes at every flight point: estimate = a realistic INS error (+ bias), truth zero INS
  // error (+ a different true bias).
  kit::ProcessorChecks checks(bool with_bias, std::size_t points = 2) const {
    kit::ProcessorChecks c;
    const int n = with_bias ? 16 : 15;
    Eigen::VectorXd estimate = Eigen::VectorXd::Zero(n), truth = Eigen::VectorXd::Zero(n);
    estimate.head(15) = kit::reference_inertial_error();
    if (with_bias) {
      estimate(15) = 4.0;
      truth(15) = -2.0;
    }
    const auto points_all = conformance::flight_points();
    for (std::size_t k = 0; k < points && k < points_all.size(); ++k)
      c.probes.push_back({points_all[k], estimate, truth});
    c.simulate_samples = 1000;  // std within 11 %: still catches a wrong unit; keeps ASan runs short
    c.inertial_block = ins.get();
    c.inertial_error = kit::reference_inertial_error();
    return c;
  }
};

}  // namespace

TEST(PositionConformance, WithAndWithoutLeverArm) {
  const Fixture f;
  for (const char* yaml : {"sigma: [3, 3, 5]", "sigma: 2\nlever_arm_b: [1.0, -0.5, 0.3]"}) {
    SCOPED_TRACE(yaml);
    const auto p = kit::make_configured<pntfuse::sensors::PositionProcessor>(yaml, "gps", f.blocks);
    kit::check_measurement_processor(*p, f.checks(false));
  }
  kit::expect_config_rejected<pntfuse::sensors::PositionProcessor>(
      {{"sigma: -1", "sigma"}, {"sigma: [1, 2]", "sigma"}, {"{}", "sigma"},
       {"sigma: 1\nins_block: nope", "ins_block"}, {"sigma: 1\nlever_arm_b: [1, 2]", "lever_arm_b"}},
      f.blocks);
}

TEST(AltitudeConformance, Barometer) {
  const Fixture f;
  const auto p = kit::make_configured<pntfuse::sensors::AltitudeProcessor>("sigma: 1.5", "baro", f.blocks);
  kit::check_measurement_processor(*p, f.checks(false));
  kit::expect_config_rejected<pntfuse::sensors::AltitudeProcessor>(
      {{"sigma: 0", "sigma"}, {"sigma: [1, 2]", "sigma"}, {"sigma: 1\nins_block: map_bias", "ins_block"}},
      f.blocks);
}

TEST(NedVelocityConformance, Velocity) {
  const Fixture f;
  const auto p = kit::make_configured<pntfuse::sensors::NedVelocityProcessor>("sigma: [0.05, 0.05, 0.1]",
                                                                              "vel", f.blocks);
  kit::check_measurement_processor(*p, f.checks(false));
  kit::expect_config_rejected<pntfuse::sensors::NedVelocityProcessor>(
      {{"sigma: -0.1", "sigma"}, {"sigma: fast", "sigma"}}, f.blocks);
}

TEST(BodyVelocityConformance, DopplerWithLeverArmAndMounting) {
  const Fixture f;
  for (const char* yaml : {"sigma: 0.03",
                           "sigma: [0.03, 0.03, 0.05]\nlever_arm_b: [2, 0, 1]\n"
                           "sensor_rotation_rpy_deg: [0, 5, 90]"}) {
    SCOPED_TRACE(yaml);
    const auto p = kit::make_configured<pntfuse::sensors::BodyVelocityProcessor>(yaml, "dvl", f.blocks);
    kit::check_measurement_processor(*p, f.checks(false));
  }
  kit::expect_config_rejected<pntfuse::sensors::BodyVelocityProcessor>(
      {{"sigma: 0", "sigma"}, {"sigma: 1\nsensor_rotation_rpy_deg: [1, 2]", "sensor_rotation_rpy_deg"}},
      f.blocks);
}

TEST(MagneticAnomalyConformance, SmoothMapWithBias) {
  // A smooth synthetic field around the first flight point (39.8° N, 84° W), 0.001° cells.
  const std::string map = ::testing::TempDir() + "/conformance_anomaly.asc";
  {
    std::ofstream out(map);
    const int n = 121;
    out << "ncols " << n << "\nnrows " << n << "\nxllcorner -84.06\nyllcorner 39.74\ncellsize 0.001\n";
    out.precision(10);
    for (int row = 0; row < n; ++row) {
      const double lat = 39.74 + (n - 1 - row + 0.5) * 0.001;
      for (int col = 0; col < n; ++col) {
        const double lon = -84.06 + (col + 0.5) * 0.001;
        out << 150.0 * std::sin(2 * M_PI * (lon + 84.0) / 0.05) * std::cos(2 * M_PI * (lat - 39.8) / 0.07) +
                   2000.0 * (lat - 39.8)
            << (col + 1 < n ? " " : "\n");
      }
    }
  }
  const Fixture f;
  for (const char* method : {"bicubic", "bilinear"}) {
    SCOPED_TRACE(method);
    const std::string yaml = "map: " + map + "\nsigma: 5\nbias_block: map_bias\ninterpolation: " + method;
    const auto p = kit::make_configured<pntfuse::sensors::MagneticAnomalyProcessor>(yaml, "mag", f.blocks);
    auto checks = f.checks(true, 1);  // the second flight point is off this map
    if (std::string(method) == "bilinear") checks.jacobian_rel_tol = 1e-3;  // kinks at cell edges
    kit::check_measurement_processor(*p, checks);
  }
  kit::expect_config_rejected<pntfuse::sensors::MagneticAnomalyProcessor>(
      {{"map: " + map + "\nsigma: -5", "sigma"},
       {"map: /nonexistent/map.asc\nsigma: 5", "map"},
       {"map: " + map + "\nsigma: 5\ninterpolation: cubic", "interpolation"},
       {"map: " + map + "\nsigma: 5\nbias_block: ins", "bias_block"},
       {"map: " + map + "\nsigma: 5\nbias_block: nothing", "bias_block"}},
      f.blocks);
}
