#pragma once
// beacon_range: slant range from the vehicle to a ground beacon at a known geodetic position,
// optionally plus a range bias held in a FOGM state block (`bias_block`).
//   z = |r_vehicle − r_beacon| + b + v,   v ~ N(0, sigma²)   (ECEF, metres)
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/sensor_helpers.hpp>

namespace beacon {

// Where the beacon is and which touched states the range depends on.
struct RangeGeometry {
  Eigen::Vector3d beacon_ecef_m = Eigen::Vector3d::Zero();
  pntfuse::Index3 pos{0, 1, 2};  // indices of the INS position errors in x_touched
  int bias = -1;                 // index of the range bias in x_touched, −1 without
};

// Range at the reference corrected by the touched-state estimate x (δp = indicated − true, NED
// metres); `H` (1 x n) receives ∂range/∂x when non-null.
double predict_range_m(const RangeGeometry& geometry, const pntfuse::NavSolution& reference,
                       const Eigen::VectorXd& x, Eigen::MatrixXd* H);

class BeaconRange final : public pntfuse::MeasurementProcessor {
 public:
  void configure(const pntfuse::ConfigNode& config) override;
  std::vector<std::string> block_labels() const override;
  bool generate_model(const pntfuse::Measurement& measurement, const pntfuse::NavSolution& reference,
                      const Eigen::VectorXd& x_touched, pntfuse::MeasurementModel& model) const override;
  bool has_measurement_function() const override { return true; }
  void measurement_function(const pntfuse::NavSolution& reference, const Eigen::VectorXd& x_hat,
                            const Eigen::VectorXd& x, Eigen::VectorXd& h) const override;
  bool simulate(const pntfuse::NavSolution& truth, const Eigen::VectorXd& true_touched, pntfuse::Rng& rng,
                pntfuse::Measurement& out) const override;

 private:
  RangeGeometry geometry_;
  Eigen::VectorXd sigma_m_ = Eigen::VectorXd::Ones(1);
  std::vector<std::string> labels_;
};

}  // namespace beacon
