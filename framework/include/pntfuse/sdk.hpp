#pragma once
// Umbrella header: everything a plugin author needs.
#include <pntfuse/config.hpp>
#include <pntfuse/discretize.hpp>
#include <pntfuse/earth.hpp>
#include <pntfuse/fusion_strategy.hpp>
#include <pntfuse/kalman.hpp>
#include <pntfuse/logging.hpp>
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/plugin.hpp>
#include <pntfuse/registration.hpp>
#include <pntfuse/rotation.hpp>
#include <pntfuse/sensor_helpers.hpp>
#include <pntfuse/state_block.hpp>
#include <pntfuse/strapdown.hpp>
#include <pntfuse/types.hpp>
#include <pntfuse/value_calls.hpp>
#include <pntfuse/version.hpp>
