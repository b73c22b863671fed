#include "position.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_MEASUREMENT_PROCESSOR(pntfuse::sensors::PositionProcessor, "position", "1.0.0",
                                       "GNSS position fix (lat, lon, alt) with optional antenna lever arm")
