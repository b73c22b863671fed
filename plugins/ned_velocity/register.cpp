#include "ned_velocity.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_MEASUREMENT_PROCESSOR(pntfuse::sensors::NedVelocityProcessor, "ned_velocity", "1.0.0",
                                       "Velocity wrt Earth resolved in NED")
