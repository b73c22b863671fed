#include "ukf.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_FUSION_STRATEGY(pntfuse::fusion::Ukf, "ukf", "1.0.0",
                                 "Unscented Kalman filter (scaled sigma points; alpha, beta, kappa)")
