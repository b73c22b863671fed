#pragma once
// Value-returning forms of the plugin interfaces' workspace calls, for tests, tools and one-off
// calls (each allocates its result). The host's hot path uses the workspace forms directly.
#include <pntfuse/discretize.hpp>
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/state_block.hpp>

#include <optional>

namespace pntfuse {

inline DiscreteDynamics dynamics_of(const StateBlock& block, const NavSolution& reference, double t_from_s,
                                    double t_to_s, bool split_noise = false) {
  DiscreteDynamics out;
  block.generate_dynamics(reference, t_from_s, t_to_s, split_noise, out);
  return out;
}

inline DiscreteDynamics discretized(const ContinuousModel& model, double dt_s, bool split_noise) {
  DiscreteDynamics out;
  discretize(model, dt_s, split_noise, out);
  return out;
}

inline std::optional<MeasurementModel> model_of(const MeasurementProcessor& processor, const Measurement& measurement,
                                                const NavSolution& reference, const Eigen::VectorXd& x_touched) {
  MeasurementModel model;
  if (!processor.generate_model(measurement, reference, x_touched, model)) return std::nullopt;
  return model;
}

inline std::optional<Measurement> simulated_by(const MeasurementProcessor& processor, const NavSolution& truth,
                                               const Eigen::VectorXd& true_touched, Rng& rng) {
  Measurement out;
  if (!processor.simulate(truth, true_touched, rng, out)) return std::nullopt;
  return out;
}

// h(x) over the touched states, linearized about x_hat where the processor needs a fallback.
inline Eigen::VectorXd h_of(const MeasurementProcessor& processor, const NavSolution& reference,
                            const Eigen::VectorXd& x_hat, const Eigen::VectorXd& x) {
  Eigen::VectorXd h;
  processor.measurement_function(reference, x_hat, x, h);
  return h;
}

}  // namespace pntfuse
