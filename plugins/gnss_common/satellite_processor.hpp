#pragma once
// What gnss_pseudorange and gnss_pseudorange_rate share: the touched blocks (the INS error block
// and a `clock` block), the constellation and visibility, and the measurement layout. A
// simulated measurement carries the PRNs it was made from, z = [prn_1 .. prn_m, value_1 ..
// value_m], so the model rows are those satellites even where the INS solution and the truth
// disagree on visibility (at the mask edge); in covariance mode the satellites visible from the
// reference are used. docs/models/gnss.md.
#include "constellation.hpp"

#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/sensor_helpers.hpp>

namespace pntfuse::gnss {

class SatelliteProcessor : public MeasurementProcessor {
 public:
  std::vector<std::string> block_labels() const override { return {ins_.label, clock_.label}; }
  bool has_measurement_function() const override { return true; }
  const ConstellationConfig& constellation() const { return constellation_; }

 protected:
  // Reads sigma (`sigma_key`, > 0), clock_block, the constellation keys; `needs` as resolve_ins_block.
  void configure_common(const ConfigNode& config, const char* sigma_key, unsigned needs);
  // The satellites of a model about `reference` (at reference.t_s): those visible from it. With a
  // measurement, its satellites (first half of z) must be the same, else count = 0 and the
  // measurement is skipped (a satellite crossing the mask or changing rank between the truth and
  // the INS solution; measurement_function() has only the reference to go by).
  PrnList model_prns(const Measurement& measurement, const NavSolution& reference) const;
  // Fills out.z = [prns, values] from the truth; false when no satellite is visible.
  template <class Value>
  bool simulate_rows(const NavSolution& truth, Rng& rng, Measurement& out, const Value& value) const {
    const PrnList prns = visible_prns(constellation_, truth.lat_rad, truth.lon_rad, truth.alt_m, truth.t_s);
    if (prns.count == 0) return false;
    const Eigen::Index m = prns.count;
    out.t_s = truth.t_s;
    out.z.resize(2 * m);
    for (Eigen::Index i = 0; i < m; ++i) {
      const int prn = prns.prn[static_cast<std::size_t>(i)];
      out.z(i) = prn;
      out.z(m + i) = value(prn);
    }
    add_gaussian_noise(sigma_, rng, out.z.tail(m));
    return true;
  }
  // The end of generate_model(): R = σ² I, and with a measurement z (its values) and
  // h = measurement_function(x̂); in covariance mode both empty.
  bool complete_model(const Measurement& measurement, const NavSolution& reference, const Eigen::VectorXd& x_touched,
                      MeasurementModel& model) const;
  static PrnList single(int prn) {
    PrnList one;
    one.prn[0] = prn;
    one.count = 1;
    return one;
  }
  int clock_column(int state) const { return ins_.size + state; }  // 0: bias, 1: drift

  InsStates ins_;
  NamedState clock_;
  ConstellationConfig constellation_;
  double sigma_ = 1.0;
};

}  // namespace pntfuse::gnss
