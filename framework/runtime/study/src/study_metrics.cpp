#include "study_internal.hpp"

#include <pntfuse/runtime/derived_quantities.hpp>

#include <cmath>
#include <limits>

namespace pntfuse::runtime {

namespace {

constexpr double kTimeSlack_s = 1e-6;  // events closer than this are one (docs/scenario.md)

// Epoch rows [first, last] of the metric's window (at: the one row at or before the time).
std::pair<std::size_t, std::size_t> window_rows(const StudyMetric& m, const std::vector<double>& t_s, double t0_s) {
  const std::size_t n = t_s.size();
  if (m.reducer == Reducer::first_exceeds) return {0, n - 1};
  if (m.reducer == Reducer::at) {
    if (m.at_end) return {n - 1, n - 1};
    std::size_t row = n;
    for (std::size_t r = 0; r < n && t_s[r] - t0_s <= m.from_s + kTimeSlack_s; ++r) row = r;
    return {row, row};
  }
  std::size_t first = n, last = n;
  for (std::size_t r = 0; r < n; ++r) {
    const double t = t_s[r] - t0_s;
    if (t < m.from_s - kTimeSlack_s || (m.to_s && t > *m.to_s + kTimeSlack_s)) continue;
    if (first == n) first = r;
    last = r;
  }
  return {first, last};
}

}  // namespace

std::string metric_problem(const StudyMetric& metric, const RunPlan& plan) {
  const std::string quantity = quantity_problem(plan.layout->state_names(), metric.quantity);
  if (!quantity.empty()) return "quantity: " + quantity;
  if (window_rows(metric, plan.epoch_times_s, plan.span.file_t0_s).first >= plan.epoch_times_s.size())
    return "no propagation epoch in the metric's window (the run spans " +
           number_text(plan.span.t_start_s - plan.span.file_t0_s) + " to " +
           number_text(plan.span.t_end_s - plan.span.file_t0_s) + " s after the truth file's first sample)";
  return "";
}

double evaluate_metric(const StudyMetric& m, const CovarianceResult& result, double t0_s) {
  const std::vector<double> series = quantity_series(result, m.quantity);
  const auto [first, last] = window_rows(m, result.t_s, t0_s);
  switch (m.reducer) {
    case Reducer::at: return m.scale * series[first];
    case Reducer::first_exceeds:
      for (std::size_t r = 0; r < series.size(); ++r)
        if (m.scale * series[r] > m.threshold) return result.t_s[r] - t0_s;
      return std::numeric_limits<double>::infinity();
    default: break;
  }
  double max = series[first], min = series[first], sum = 0.0, sum_sq = 0.0;
  for (std::size_t r = first; r <= last; ++r) {
    max = std::max(max, series[r]);
    min = std::min(min, series[r]);
    sum += series[r];
    sum_sq += series[r] * series[r];
  }
  const double count = static_cast<double>(last - first + 1);
  switch (m.reducer) {
    case Reducer::max: return m.scale * max;
    case Reducer::min: return m.scale * min;
    case Reducer::rms: return m.scale * std::sqrt(sum_sq / count);
    default: return m.scale * sum / count;
  }
}

bool requirement_met(const StudyRequirement& r, double value) {
  if (std::isnan(value)) return false;
  return (!r.max || value <= *r.max) && (!r.min || value >= *r.min);
}

}  // namespace pntfuse::runtime
