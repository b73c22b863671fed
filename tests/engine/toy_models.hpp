#pragma once
// Small StateBlock / MeasurementProcessor classes for the engine and fusion tests. They ignore
// the NavSolution reference: their states are the full state of a toy problem, not INS errors.
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/state_block.hpp>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pntfuse::toy {

template <class T, class... Args>
std::shared_ptr<T> make(const std::string& label, Args&&... args) {
  auto plugin = std::make_shared<T>(std::forward<Args>(args)...);
  PluginContext context;
  context.label = label;
  plugin->attach(std::move(context));
  return plugin;
}

// Constant velocity in `dims` axes: states pos_0.., vel_0.. (or pos, vel in 1-D); white
// acceleration with spectral densities q_i (m²/s³), one Qd term per named source:
// Φ = [I, Δt I; 0, I], Qd_i = q_i [Δt³/3 I, Δt²/2 I; Δt²/2 I, Δt I].
class ConstantVelocityBlock final : public StateBlock {
 public:
  ConstantVelocityBlock(int dims, double sigma_pos_m, double sigma_vel_mps,
                        std::vector<std::pair<std::string, double>> noise, bool with_propagate = false);
  void configure(const ConfigNode&) override {}
  std::vector<std::string> state_names() const override;
  Eigen::MatrixXd initial_covariance() const override;
  void generate_dynamics(const NavSolution&, double t_from_s, double t_to_s, bool split_noise,
                         DiscreteDynamics& out) const override;
  bool has_nonlinear_dynamics() const override { return with_propagate_; }
  void propagate_state(const NavSolution&, double t_from_s, double t_to_s, const Eigen::VectorXd& x_from,
                       Eigen::VectorXd& x_to) const override;

 private:
  Eigen::MatrixXd transition(double dt_s) const;
  int dims_;
  double sigma_pos_m_, sigma_vel_mps_;
  std::vector<std::pair<std::string, double>> noise_;
  bool with_propagate_;  // also propagate nonlinearly, with x ↦ Φ x
};

// Scalar random walk "value" with spectral density q, through the SDK's default
// generate_dynamics (continuous model F = 0, one noise source "drift").
class RandomWalkBlock final : public StateBlock {
 public:
  RandomWalkBlock(double sigma0, double q) : sigma0_(sigma0), q_(q) {}
  void configure(const ConfigNode&) override {}
  std::vector<std::string> state_names() const override { return {"value"}; }
  Eigen::MatrixXd initial_covariance() const override;
  std::optional<ContinuousModel> continuous_model(const NavSolution&) const override;

 private:
  double sigma0_, q_;
};

// Fixed matrices, whatever the interval: names, P0, Φ, Qd terms, optional propagate.
class GenericBlock final : public StateBlock {
 public:
  std::vector<std::string> names;
  Eigen::MatrixXd P0, Phi;
  std::vector<NoiseTerm> terms;
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> propagate;  // set before the engine is built
  std::function<void()> before_dynamics;  // e.g. throws

  void configure(const ConfigNode&) override {}
  std::vector<std::string> state_names() const override { return names; }
  Eigen::MatrixXd initial_covariance() const override { return P0; }
  void generate_dynamics(const NavSolution&, double, double, bool split_noise, DiscreteDynamics& out) const override;
  bool has_nonlinear_dynamics() const override { return static_cast<bool>(propagate); }
  void propagate_state(const NavSolution&, double, double, const Eigen::VectorXd& x_from,
                       Eigen::VectorXd& x_to) const override {
    x_to = propagate(x_from);
  }
};

// z = H x + v, v ~ N(0, R), over the blocks `labels`; measurement function H x. The hooks may
// tamper with the model or the measurement function's output (wrong sizes, throws) to exercise
// the engine's checks.
class LinearProcessor final : public MeasurementProcessor {
 public:
  LinearProcessor(std::vector<std::string> labels, Eigen::MatrixXd H, Eigen::MatrixXd R,
                  bool with_h_of_x = true)
      : labels_(std::move(labels)), H_(std::move(H)), R_(std::move(R)), with_h_of_x_(with_h_of_x) {}
  void configure(const ConfigNode&) override {}
  std::vector<std::string> block_labels() const override { return labels_; }
  bool generate_model(const Measurement& measurement, const NavSolution&, const Eigen::VectorXd& x_touched,
                      MeasurementModel& model) const override;
  bool has_measurement_function() const override { return with_h_of_x_; }
  void measurement_function(const NavSolution&, const Eigen::VectorXd&, const Eigen::VectorXd& x,
                            Eigen::VectorXd& h) const override;
  bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                Measurement& out) const override;

  std::function<void(MeasurementModel&)> tamper;
  std::function<void(Eigen::VectorXd&)> tamper_h;
  mutable Eigen::VectorXd last_x_touched;  // single-threaded tests only

 private:
  std::vector<std::string> labels_;
  Eigen::MatrixXd H_, R_;
  bool with_h_of_x_;
};

// Ranges from the 2-D position (states pos_0, pos_1 of a 2-D constant-velocity block) to
// beacons at known positions, white noise σ: h_i = |p − b_i|, H_i = (p − b_i)ᵀ / |p − b_i|.
class RangeProcessor final : public MeasurementProcessor {
 public:
  RangeProcessor(std::string block, std::vector<Eigen::Vector2d> beacons, double sigma_m)
      : block_(std::move(block)), beacons_(std::move(beacons)), sigma_m_(sigma_m) {}
  void configure(const ConfigNode&) override {}
  std::vector<std::string> block_labels() const override { return {block_}; }
  bool generate_model(const Measurement& measurement, const NavSolution&, const Eigen::VectorXd& x_touched,
                      MeasurementModel& model) const override;
  bool has_measurement_function() const override { return true; }
  void measurement_function(const NavSolution&, const Eigen::VectorXd&, const Eigen::VectorXd& x,
                            Eigen::VectorXd& h) const override {
    h = ranges(x);
  }
  bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                Measurement& out) const override;
  Eigen::VectorXd ranges(const Eigen::VectorXd& x) const;

 private:
  std::string block_;
  std::vector<Eigen::Vector2d> beacons_;
  double sigma_m_;
};

}  // namespace pntfuse::toy
