#include "altitude.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_MEASUREMENT_PROCESSOR(pntfuse::sensors::AltitudeProcessor, "altitude", "1.0.0",
                                       "Barometric altimeter: height above the ellipsoid")
