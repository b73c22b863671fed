// The beacon_range plugin against the pntfuse conformance kit and against closed forms.
#include <pntfuse/value_calls.hpp>
#include "beacon_range.hpp"

#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>
#include <pntfuse/testing/conformance.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

using pntfuse::BlockInfo;
namespace kit = pntfuse::testing;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// What the host tells the processor about the scenario's blocks: the INS block is the kit's
// reference pinson15_ned (the installed plugin), which its sign/frame check then uses.
std::vector<BlockInfo> scenario_blocks() {
  static const auto ins = kit::reference_inertial_block("ins");
  return {kit::block_info(*ins, "pinson15_ned"), {"range_bias", "fogm", {"value"}, false}};
}

const char* kConfig =
    "beacon_lat_deg: 45.0\nbeacon_lon_deg: 7.0\nbeacon_alt_m: 250.0\nsigma: 2.5\n"
    "bias_block: range_bias\n";

pntfuse::NavSolution at(double lat_deg, double lon_deg, double alt_m) {
  pntfuse::NavSolution nav;
  nav.t_s = 10.0;
  nav.lat_rad = lat_deg * kDeg;
  nav.lon_rad = lon_deg * kDeg;
  nav.alt_m = alt_m;
  nav.v_ned = Eigen::Vector3d(20.0, -5.0, 0.5);
  nav.C_b_n = pntfuse::dcm_from_euler(0.02, -0.01, 1.2);
  return nav;
}

// Including the sign/frame check: the truth displaced by the kit's reference INS error, with
// that error as the estimate, must predict the range at the truth.
TEST(BeaconRange, PassesTheConformanceKit) {
  const auto processor = kit::make_configured<beacon::BeaconRange>(kConfig, "beacon", scenario_blocks());
  ASSERT_EQ(processor->block_labels(), (std::vector<std::string>{"ins", "range_bias"}));
  kit::ProcessorChecks checks;
  Eigen::VectorXd estimate = Eigen::VectorXd::Zero(16);
  estimate.head(15) = kit::reference_inertial_error();
  estimate(15) = 3.0;  // range bias estimate, m
  Eigen::VectorXd truth_states = Eigen::VectorXd::Zero(16);
  truth_states(15) = -1.5;  // true range bias; INS errors are zero in the truth
  // About 2 km north-east of the beacon and 150 m above it; then 40 km west, 3 km up.
  checks.probes.push_back({at(45.013, 7.018, 400.0), estimate, truth_states});
  checks.probes.push_back({at(45.0, 6.49, 3250.0), estimate, truth_states});
  kit::check_measurement_processor(*processor, checks);
}

TEST(BeaconRange, WithoutBiasBlockTouchesOnlyTheIns) {
  const auto processor = kit::make_configured<beacon::BeaconRange>(
      "beacon_lat_deg: -33.9\nbeacon_lon_deg: 151.2\nbeacon_alt_m: 20\nsigma: 1", "beacon",
      scenario_blocks());
  EXPECT_EQ(processor->block_labels(), std::vector<std::string>{"ins"});
  kit::ProcessorChecks checks;
  checks.probes.push_back({at(-33.85, 151.25, 500.0), {}, {}});
  kit::check_measurement_processor(*processor, checks);
}

TEST(BeaconRange, MatchesClosedFormRanges) {
  // Beacon and vehicle on the equator at zero height, 0.1° apart: the chord 2 a sin(Δλ/2).
  const auto equator = kit::make_configured<beacon::BeaconRange>(
      "beacon_lat_deg: 0\nbeacon_lon_deg: 0\nbeacon_alt_m: 0\nsigma: 1", "b", scenario_blocks());
  const auto model = model_of(*equator, {0.0, Eigen::VectorXd::Zero(1)}, at(0.0, 0.1, 0.0),
                                             Eigen::VectorXd::Zero(15));
  ASSERT_TRUE(model);
  const double chord = 2.0 * pntfuse::earth::kSemiMajorAxis_m * std::sin(0.05 * kDeg);
  EXPECT_NEAR(model->h(0), chord, 1e-6);
  // The line of sight is (almost) due west of the vehicle: an indicated east error makes the
  // predicted range shorter one for one, north and down errors do nothing (to Δλ/2).
  EXPECT_NEAR(model->H(0, 1), -1.0, 1e-6);
  EXPECT_NEAR(model->H(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(model->H(0, 2), 0.0, 1e-3);

  // Vehicle 1 km straight above the beacon: range 1 km, an indicated down error δp_d means the
  // true vehicle is δp_d higher, so the range grows: ∂h/∂δp_d = +1.
  const auto above = kit::make_configured<beacon::BeaconRange>(
      "beacon_lat_deg: 52\nbeacon_lon_deg: 4\nbeacon_alt_m: 10\nsigma: 1", "b", scenario_blocks());
  const auto vertical = model_of(*above, {0.0, Eigen::VectorXd::Zero(1)}, at(52.0, 4.0, 1010.0),
                                              Eigen::VectorXd::Zero(15));
  ASSERT_TRUE(vertical);
  EXPECT_NEAR(vertical->h(0), 1000.0, 1e-6);
  EXPECT_NEAR(vertical->H(0, 2), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(vertical->R(0, 0), 1.0);
}

TEST(BeaconRange, EstimateCorrectsADisplacedReference) {
  // The INS says 10 m north and 4 m west of the truth; handing that error as the estimate must
  // give the range at the truth (errors are indicated − true).
  const auto processor = kit::make_configured<beacon::BeaconRange>(kConfig, "b", scenario_blocks());
  const pntfuse::NavSolution truth = at(45.01, 7.01, 300.0);
  pntfuse::NavSolution indicated = truth;
  indicated.lat_rad += 10.0 / (pntfuse::earth::meridian_radius_m(truth.lat_rad) + truth.alt_m);
  indicated.lon_rad -= 4.0 / ((pntfuse::earth::transverse_radius_m(truth.lat_rad) + truth.alt_m) *
                              std::cos(truth.lat_rad));
  Eigen::VectorXd error = Eigen::VectorXd::Zero(16);
  error.head(2) << 10.0, -4.0;
  const pntfuse::Measurement z{0.0, Eigen::VectorXd::Zero(1)};
  const auto at_truth = model_of(*processor, z, truth, Eigen::VectorXd::Zero(16));
  const auto corrected = model_of(*processor, z, indicated, error);
  const auto uncorrected = model_of(*processor, z, indicated, Eigen::VectorXd::Zero(16));
  ASSERT_TRUE(at_truth && corrected && uncorrected);
  EXPECT_NEAR(corrected->h(0), at_truth->h(0), 1e-5);
  EXPECT_GT(std::abs(uncorrected->h(0) - at_truth->h(0)), 5.0);
}

TEST(BeaconRange, RejectsBadConfiguration) {
  kit::expect_config_rejected<beacon::BeaconRange>(
      {
          {"beacon_lat_deg: 95\nbeacon_lon_deg: 7\nbeacon_alt_m: 0\nsigma: 1", "beacon_lat_deg"},
          {"beacon_lat_deg: 45\nbeacon_lon_deg: 181\nbeacon_alt_m: 0\nsigma: 1", "beacon_lon_deg"},
          {"beacon_lat_deg: 45\nbeacon_alt_m: 0\nsigma: 1", "beacon_lon_deg"},
          {"beacon_lat_deg: 45\nbeacon_lon_deg: 7\nbeacon_alt_m: high\nsigma: 1", "beacon_alt_m"},
          {"beacon_lat_deg: 45\nbeacon_lon_deg: 7\nbeacon_alt_m: 0\nsigma: 0", "sigma"},
          {"beacon_lat_deg: 45\nbeacon_lon_deg: 7\nbeacon_alt_m: 0\nsigma: -2", "sigma"},
          {"beacon_lat_deg: 45\nbeacon_lon_deg: 7\nbeacon_alt_m: 0\nsigma: 1\nbias_block: nope",
           "bias_block"},
          {"beacon_lat_deg: 45\nbeacon_lon_deg: 7\nbeacon_alt_m: 0\nsigma: 1\nbias_block: ins",
           "bias_block"},
      },
      scenario_blocks());
}

TEST(BeaconRange, NeedsAnInsBlock) {
  auto processor = std::make_unique<beacon::BeaconRange>();
  pntfuse::PluginContext context;
  context.label = "b";
  context.blocks = {scenario_blocks()[1]};
  processor->attach(context);
  EXPECT_THROW(processor->configure(pntfuse::parse_config(
                   "beacon_lat_deg: 45\nbeacon_lon_deg: 7\nbeacon_alt_m: 0\nsigma: 1")),
               pntfuse::ConfigError);
}

}  // namespace
