#pragma once
// MeasurementProcessor: turns a sensor's measurement into a model over the blocks it touches.
#include <pntfuse/plugin.hpp>

namespace pntfuse {

class PNTFUSE_SDK_API MeasurementProcessor : public Plugin {
 public:
  ~MeasurementProcessor() override;

  // Labels of the state blocks this processor's H spans, in column order. Valid after configure().
  virtual std::vector<std::string> block_labels() const = 0;

  // Model of `measurement` about `reference`, given the current estimate of the touched states
  // (concatenated in block_labels() order), written into `model` (this processor's workspace,
  // holding its previous model: same-size assignments allocate nothing). Set H (m x n_touched)
  // and R (m x m); with a measurement (z not empty) also z and h (m), otherwise (covariance
  // mode) leave z and h empty. Return false to skip the measurement (e.g. off the map); the
  // host counts it.
  virtual bool generate_model(const Measurement& measurement, const NavSolution& reference,
                              const Eigen::VectorXd& x_touched, MeasurementModel& model) const = 0;
  // Processors with a nonlinear h say so here (asked once, at start) and implement
  // measurement_function(): h(x) (m entries) over the touched states x about `reference`, for
  // sigma-point strategies and the conformance kit. x_hat is the estimate generate_model() was
  // given (a fallback linearization point, e.g. for sigma points that leave a map).
  virtual bool has_measurement_function() const { return false; }
  virtual void measurement_function(const NavSolution& reference, const Eigen::VectorXd& x_hat,
                                    const Eigen::VectorXd& x, Eigen::VectorXd& h) const;
  // A noisy measurement of the truth into `out` (this processor's workspace; set t_s and z).
  // `true_touched` holds the true values of the touched states: zero for INS error blocks (the
  // truth has no INS error), the simulated realization for random process blocks (e.g. a map
  // bias). Return false when no measurement is possible (e.g. off the map).
  virtual bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                        Measurement& out) const = 0;
};

}  // namespace pntfuse
