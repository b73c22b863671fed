#pragma once
// Shared fixtures of the built-in plugins' conformance tests: reference points along a
// manoeuvring flight (specific force and body rate set, so every coupling of the error model is
// exercised). The INS block is the kit's reference_inertial_block() (the built pinson15_ned.so).
#include <pntfuse/testing/conformance.hpp>

#include <vector>

namespace conformance {

std::vector<pntfuse::NavSolution> flight_points();

}  // namespace conformance
