#include "beacon_range.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_MEASUREMENT_PROCESSOR(beacon::BeaconRange, "beacon_range", "1.0.0",
                                       "Slant range to a ground beacon at a known geodetic position")
