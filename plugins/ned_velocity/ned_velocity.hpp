#pragma once
// Velocity wrt Earth in NED: z = v^n + noise, h(x) = v̂^n − δv^n, H = −I on vel.
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/sensor_helpers.hpp>

namespace pntfuse::sensors {

class NedVelocityProcessor final : public MeasurementProcessor {
 public:
  void configure(const ConfigNode& config) override;
  std::vector<std::string> block_labels() const override { return {ins_.label}; }
  bool generate_model(const Measurement& measurement, const NavSolution& reference,
                      const Eigen::VectorXd& x_touched, MeasurementModel& model) const override;
  bool has_measurement_function() const override { return true; }
  void measurement_function(const NavSolution& reference, const Eigen::VectorXd& x_hat,
                            const Eigen::VectorXd& x, Eigen::VectorXd& h) const override;
  bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                Measurement& out) const override;

 private:
  InsStates ins_;
  Eigen::Vector3d sigma_ned_m_s_ = Eigen::Vector3d::Ones();
};

}  // namespace pntfuse::sensors
