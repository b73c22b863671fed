// The out-of-tree example processor (examples/beacon_range) in the tree build, with the kit's
// reference inertial block (pinson15_ned), which adds the sign/frame convention check.
#include "common.hpp"

#include <beacon_range.hpp>

#include <gtest/gtest.h>

namespace kit = pntfuse::testing;

TEST(BeaconRangeConformance, WithTheReferenceInertialBlock) {
  const auto ins = kit::reference_inertial_block();
  const std::vector<pntfuse::BlockInfo> blocks{kit::block_info(*ins, "pinson15_ned"),
                                               {"range_bias", "fogm", {"value"}, false}};
  const auto beacon = kit::make_configured<beacon::BeaconRange>(
      "beacon_lat_deg: 39.81\nbeacon_lon_deg: -83.99\nbeacon_alt_m: 260\nsigma: 5\n"
      "bias_block: range_bias",
      "beacon", blocks);
  kit::ProcessorChecks checks;  // inertial_block, inertial_error: the reference ones
  Eigen::VectorXd estimate = Eigen::VectorXd::Zero(16), truth = Eigen::VectorXd::Zero(16);
  estimate.head(15) = kit::reference_inertial_error();
  estimate(15) = 1.0;
  truth(15) = 0.5;
  for (const auto& point : conformance::flight_points()) checks.probes.push_back({point, estimate, truth});
  kit::check_measurement_processor(*beacon, checks);
}
