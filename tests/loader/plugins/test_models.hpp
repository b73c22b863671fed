#pragma once
// Tiny plugins of each kind used only by the loader tests (not the real built-in ones).
#include <pntfuse/sdk.hpp>

namespace pntfuse::test {

// Two first-order Gauss-Markov states "a", "b": P0 = initial_sigma² I, F = −I/tau,
// Qc = 2 sigma²/tau I (steady-state σ = sigma). Logs one info line on configure.
class TestBlock : public StateBlock {
 public:
  void configure(const ConfigNode& config) override;
  std::vector<std::string> state_names() const override { return {"a", "b"}; }
  Eigen::MatrixXd initial_covariance() const override;
  std::optional<ContinuousModel> continuous_model(const NavSolution& reference) const override;

 private:
  double initial_sigma_ = 0.0;
  double sigma_ = 0.0;
  double tau_s_ = 0.0;
};

// Measures state "a" of `block` (default: the inertial block, else the first one) with
// noise sigma.
class TestSensor : public MeasurementProcessor {
 public:
  void configure(const ConfigNode& config) override;
  std::vector<std::string> block_labels() const override { return {block_}; }
  bool generate_model(const Measurement& measurement, const NavSolution& reference,
                      const Eigen::VectorXd& x_touched, MeasurementModel& model) const override;
  bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                Measurement& out) const override;

 private:
  std::string block_;
  int index_ = 0;
  int size_ = 0;
  double sigma_ = 0.0;
};

// Linear Kalman filter (Joseph-form update). Option `scale_R` (default 1) multiplies R, so the
// tests can see that options reach configure().
class TestFilter : public FusionStrategy {
 public:
  void configure(const ConfigNode& config) override;
  double scale_R() const { return scale_R_; }

 private:
  void do_propagate(const DiscreteDynamics& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                    Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) override;
  void do_update(const MeasurementModel& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                 Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out, UpdateResult& result) override;
  std::unique_ptr<FusionStrategy> do_clone() const override { return std::make_unique<TestFilter>(*this); }

  double scale_R_ = 1.0;
};

}  // namespace pntfuse::test
