#include "fogm.hpp"

#include <pntfuse/registration.hpp>

PNTFUSE_REGISTER_STATE_BLOCK(pntfuse::inertial::Fogm, "fogm", "1.0.0",
                             "First-order Gauss-Markov random process (sigma, tau), any dimension")
