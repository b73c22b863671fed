#include "test_models.hpp"

#include <Eigen/Dense>

namespace pntfuse::test {

void TestBlock::configure(const ConfigNode& config) {
  initial_sigma_ = config.non_negative("initial_sigma");
  sigma_ = config.non_negative("sigma", 0.0);
  tau_s_ = config.positive("tau", 100.0);
  logger().info("test_block '" + label() + "' configured");
}

Eigen::MatrixXd TestBlock::initial_covariance() const {
  return initial_sigma_ * initial_sigma_ * Eigen::MatrixXd::Identity(2, 2);
}

std::optional<ContinuousModel> TestBlock::continuous_model(const NavSolution&) const {
  ContinuousModel model;
  model.F = -Eigen::MatrixXd::Identity(2, 2) / tau_s_;
  model.noise.push_back({"driving", 2.0 * sigma_ * sigma_ / tau_s_ * Eigen::MatrixXd::Identity(2, 2)});
  return model;
}

void TestSensor::configure(const ConfigNode& config) {
  sigma_ = config.positive("sigma");
  const std::vector<BlockInfo>& blocks = context().blocks;
  if (blocks.empty()) config.fail("block", "no state blocks to measure");
  std::string fallback = blocks.front().label;
  for (const BlockInfo& b : blocks)
    if (b.inertial) fallback = b.label;
  block_ = config.string("block", fallback);
  for (const BlockInfo& b : blocks) {
    if (b.label != block_) continue;
    size_ = static_cast<int>(b.state_names.size());
    index_ = -1;
    for (int i = 0; i < size_; ++i)
      if (b.state_names[static_cast<std::size_t>(i)] == "a") index_ = i;
    if (index_ < 0) config.fail("block", "block '" + block_ + "' has no state 'a'");
  }
  // An unknown block is left for the host to report (it checks block_labels()).
}

bool TestSensor::generate_model(const Measurement& measurement, const NavSolution&, const Eigen::VectorXd& x_touched,
                                MeasurementModel& model) const {
  model.H.setZero(1, size_);
  model.H(0, index_) = 1.0;
  model.R.setConstant(1, 1, sigma_ * sigma_);
  model.z = measurement.z;
  if (measurement.z.size() > 0) {
    model.h.setConstant(1, x_touched(index_));
  } else {
    model.h.resize(0);
  }
  return true;
}

bool TestSensor::simulate(const NavSolution& truth, const Eigen::VectorXd& true_touched, Rng& rng,
                          Measurement& out) const {
  std::normal_distribution<double> noise(0.0, sigma_);
  out.t_s = truth.t_s;
  out.z.setConstant(1, true_touched(index_) + noise(rng));
  return true;
}

void TestFilter::configure(const ConfigNode& config) { scale_R_ = config.positive("scale_R", 1.0); }

void TestFilter::do_propagate(const DiscreteDynamics& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                              Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out) {
  x_out = joint.Phi * x;
  P_out = joint.Phi * P * joint.Phi.transpose() + joint.Qd;
}

void TestFilter::do_update(const MeasurementModel& joint, const Eigen::VectorXd& x, const Eigen::MatrixXd& P,
                           Eigen::VectorXd& x_out, Eigen::MatrixXd& P_out, UpdateResult& result) {
  const Eigen::MatrixXd R = scale_R_ * joint.R;
  result.S = joint.H * P * joint.H.transpose() + R;
  result.K = P * joint.H.transpose() * result.S.inverse();
  if (joint.z.size() > 0) {
    result.innovation = joint.z - joint.h;
    x_out = x + result.K * result.innovation;
  }
  const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(P.rows(), P.cols()) - result.K * joint.H;
  P_out = I_KH * P * I_KH.transpose() + result.K * R * result.K.transpose();
}

}  // namespace pntfuse::test
