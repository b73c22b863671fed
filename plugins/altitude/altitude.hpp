#pragma once
// Barometric altimeter: z = height above the ellipsoid (m) + noise. Height is minus the down
// coordinate, so with δp_d = indicated − true down, true h = ĥ + δp_d:
//   h(x) = ĥ + δp_d,  H = +1 on pos_d.
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/sensor_helpers.hpp>

namespace pntfuse::sensors {

class AltitudeProcessor final : public MeasurementProcessor {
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
  Eigen::VectorXd sigma_m_ = Eigen::VectorXd::Ones(1);
};

}  // namespace pntfuse::sensors
