#include "pinson15_ned.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_STATE_BLOCK(pntfuse::inertial::Pinson15Ned, "pinson15_ned", "1.0.0",
                             "15-state Pinson INS error model in NED (position m, velocity, tilt, "
                             "accel and gyro FOGM biases)")
