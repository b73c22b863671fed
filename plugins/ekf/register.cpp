#include "ekf.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_FUSION_STRATEGY(pntfuse::fusion::Ekf, "ekf", "1.0.0",
                                 "Extended Kalman filter, Joseph-form covariance update")
