#include "magnetic_anomaly.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_MEASUREMENT_PROCESSOR(pntfuse::sensors::MagneticAnomalyProcessor, "magnetic_anomaly", "1.0.0",
                                       "Scalar magnetometer on a magnetic anomaly map (ESRI ASCII grid, nT)")
