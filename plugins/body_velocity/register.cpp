#include "body_velocity.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_MEASUREMENT_PROCESSOR(pntfuse::sensors::BodyVelocityProcessor, "body_velocity", "1.0.0",
                                       "Doppler LiDAR: velocity wrt Earth in body/sensor axes, with lever arm")
