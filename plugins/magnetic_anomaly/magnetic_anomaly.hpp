#pragma once
// Scalar magnetometer on an anomaly map (MagNav): z = map(true position) + b + noise (nT), b the
// optional FOGM map/sensor bias (`bias_block`, state `value`). The map is sampled at the horizontal
// position only (no upward continuation: the map is taken at flight altitude). With the true
// position p − δp (pntfuse/sensor_helpers.hpp):
//   h(x) = map(p − δp) + b,  H = [−∂map/∂N, −∂map/∂E] on (pos_n, pos_e) (nT/m), +1 on b.
// Off the map or on NODATA: std::nullopt from generate_model and simulate.
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/sensor_helpers.hpp>

#include "anomaly_map.hpp"

#include <memory>

namespace pntfuse::sensors {

class MagneticAnomalyProcessor final : public MeasurementProcessor {
 public:
  void configure(const ConfigNode& config) override;
  std::vector<std::string> block_labels() const override;
  bool generate_model(const Measurement& measurement, const NavSolution& reference,
                      const Eigen::VectorXd& x_touched, MeasurementModel& model) const override;
  bool has_measurement_function() const override { return true; }
  void measurement_function(const NavSolution& reference, const Eigen::VectorXd& x_hat,
                            const Eigen::VectorXd& x, Eigen::VectorXd& h) const override;
  bool simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                Measurement& out) const override;

 private:
  InsStates ins_;
  std::string bias_label_;  // empty: no bias state
  int bias_index_ = -1;     // column of the bias within the touched vector
  int n_touched_ = 0;
  Eigen::VectorXd sigma_nT_ = Eigen::VectorXd::Ones(1);
  std::shared_ptr<const anomaly::Map> map_;  // immutable after configure()

  // North and east position errors, and the bias (0 without a bias block), of touched states x.
  Eigen::Vector2d dp_ne(const Eigen::VectorXd& x) const { return {x[ins_.pos[0]], x[ins_.pos[1]]}; }
  double bias(const Eigen::VectorXd& x) const { return bias_index_ >= 0 ? x[bias_index_] : 0.0; }
};

}  // namespace pntfuse::sensors
