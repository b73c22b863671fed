// bench_engine [--epochs N]
// CPU time of one epoch (propagate + 4 updates) of a 16-state problem through the engine and the
// EKF/UKF strategies: the engine's and the filters' own overhead, without plugins' models.
#include <pntfuse/runtime/engine.hpp>

#include "ekf.hpp"
#include "toy_models.hpp"
#include "ukf.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <ctime>

namespace pntfuse {
namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct SixteenStates {
  std::shared_ptr<toy::GenericBlock> ins = toy::make<toy::GenericBlock>("ins");
  std::shared_ptr<toy::GenericBlock> bias = toy::make<toy::GenericBlock>("map_bias");
  std::vector<std::shared_ptr<const MeasurementProcessor>> processors;

  SixteenStates() {
    for (int i = 0; i < 15; ++i) ins->names.push_back("s" + std::to_string(i));
    Eigen::MatrixXd F(15, 15);
    for (int r = 0; r < 15; ++r)
      for (int c = 0; c < 15; ++c) F(r, c) = 0.01 * std::sin(1.0 + r + 3.0 * c);
    ins->Phi = Eigen::MatrixXd::Identity(15, 15) + F;
    ins->P0 = Eigen::MatrixXd::Identity(15, 15);
    ins->terms = {NoiseTerm{"vrw", 1e-4 * Eigen::MatrixXd::Identity(15, 15)}};
    bias->names = {"value"};
    bias->Phi = Eigen::MatrixXd::Constant(1, 1, 0.999);
    bias->P0 = Eigen::MatrixXd::Constant(1, 1, 100.0);
    bias->terms = {NoiseTerm{"fogm", Eigen::MatrixXd::Constant(1, 1, 0.2)}};

    auto rows = [](int m, int first) {
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, 15);
      for (int i = 0; i < m; ++i) H(i, first + i) = 1.0;
      return H;
    };
    Eigen::MatrixXd H_mag = Eigen::MatrixXd::Zero(1, 16);
    H_mag(0, 0) = 1.0;
    H_mag.rightCols(15) = rows(1, 0) * 3.0 + rows(1, 1) * 2.0;
    processors = {
        toy::make<toy::LinearProcessor>("position", std::vector<std::string>{"ins"}, rows(3, 0),
                                        Eigen::MatrixXd::Identity(3, 3), false),
        toy::make<toy::LinearProcessor>("altitude", std::vector<std::string>{"ins"}, rows(1, 2),
                                        Eigen::MatrixXd::Identity(1, 1), false),
        toy::make<toy::LinearProcessor>("velocity", std::vector<std::string>{"ins"}, rows(3, 3),
                                        0.01 * Eigen::MatrixXd::Identity(3, 3), false),
        toy::make<toy::LinearProcessor>("magnetometer", std::vector<std::string>{"map_bias", "ins"}, H_mag,
                                        Eigen::MatrixXd::Constant(1, 1, 100.0), false)};
  }

  // Mean CPU time of one epoch in µs (CPU, not wall: the test machine is shared).
  double time_epochs(std::shared_ptr<FusionStrategy> strategy, int epochs, bool with_z) {
    runtime::FusionEngine engine({ins, bias}, processors, std::move(strategy));
    Measurement z3{0.0, with_z ? Eigen::VectorXd(Eigen::Vector3d(0.1, 0.2, 0.3)) : Eigen::VectorXd()};
    Measurement z1{0.0, with_z ? Eigen::VectorXd::Constant(1, 0.5) : Eigen::VectorXd()};
    const double start = cpu_seconds();
    for (int k = 0; k < epochs; ++k) {
      engine.propagate(NavSolution{}, k, k + 1.0);
      engine.update(0, z3, NavSolution{});
      engine.update(1, z1, NavSolution{});
      engine.update(2, z3, NavSolution{});
      engine.update(3, z1, NavSolution{});
    }
    const double s = cpu_seconds() - start;
    if (!engine.strategy().covariance().allFinite()) std::printf("warning: non-finite covariance\n");
    return 1e6 * s / epochs;
  }
};

}  // namespace
}  // namespace pntfuse

int main(int argc, char** argv) {
  int epochs = 20000;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--epochs") epochs = std::max(10, std::atoi(argv[i + 1]));
  using namespace pntfuse;
  SixteenStates problem;
  const double ekf_cov_us = problem.time_epochs(std::make_shared<fusion::Ekf>(), epochs, false);
  const double ekf_z_us = problem.time_epochs(std::make_shared<fusion::Ekf>(), epochs, true);
  const double ukf_z_us = problem.time_epochs(std::make_shared<fusion::Ukf>(), epochs / 10, true);
  std::printf("16 states, propagate + 4 updates per epoch (CPU time): ekf covariance-only %.2f us, "
              "ekf with z %.2f us, ukf with z %.2f us\n",
              ekf_cov_us, ekf_z_us, ukf_z_us);
  return 0;
}
