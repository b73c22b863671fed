#pragma once
// Internal to the study area: metric evaluation and number formatting.
#include <pntfuse/runtime/covariance_mode.hpp>
#include <pntfuse/runtime/run_plan.hpp>
#include <pntfuse/runtime/study.hpp>

#include <string>
#include <vector>

namespace pntfuse::runtime {

// Shortest text that reads back as the same double.
std::string number_text(double value);

// Why `metric` cannot be computed on runs of `plan` (unknown quantity, a window outside the
// run); "" when it can.
std::string metric_problem(const StudyMetric& metric, const RunPlan& plan);

// The metric's value on one covariance run; first_exceeds gives +inf for "never".
double evaluate_metric(const StudyMetric& metric, const CovarianceResult& result, double file_t0_s);

bool requirement_met(const StudyRequirement& requirement, double value);

}  // namespace pntfuse::runtime
