// Long-run numerical health (e2e, the shortened form of a 24 h study): over a 3 h Ottawa flight
// with an HG1700, GPS in three windows with outages between and MagNav throughout, the
// covariance stays symmetric and positive semi-definite at every epoch, in the scale of the
// states and scale-free (as correlations), through every outage and every reacquisition.
#include "../../framework/runtime/modes/src/timeline_walker.hpp"

#include <pntfuse/runtime/plugin_loader.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <filesystem>
#include <iostream>

namespace {

using namespace pntfuse;
using namespace pntfuse::runtime;

// Linearizes about the truth like the covariance mode and checks P after every epoch's updates.
class HealthDriver {
 public:
  HealthDriver(const RunPlan& plan, const Trajectory& truth, const FusionEngine& engine)
      : plan_(plan), truth_(truth), engine_(engine) {}
  bool split_noise() const { return false; }
  std::string run_name() const { return ""; }
  const NavSolution& propagation_reference(std::size_t, double t_from_s, double t_to_s) {
    return reference_ = truth_.at(0.5 * (t_from_s + t_to_s));
  }
  void propagated(std::size_t, const DiscreteDynamics&) {}
  const NavSolution& update_reference(std::size_t e) { return reference_ = truth_.at(plan_.timeline[e].t_s); }
  const Measurement* measurement(std::size_t e, std::size_t) {
    measurement_.t_s = plan_.timeline[e].t_s;
    return &measurement_;
  }
  void updated(std::size_t, const FusionEngine::Update&) {}
  void updates_done(std::size_t, bool) {}

  void epoch(Eigen::Index, std::size_t e) {
    const Eigen::MatrixXd& P = engine_.strategy().covariance();
    const double scale = P.diagonal().cwiseAbs().maxCoeff();
    asymmetry = std::max(asymmetry, (P - P.transpose()).cwiseAbs().maxCoeff() / scale);
    const Eigen::MatrixXd S = 0.5 * (P + P.transpose());
    const double min_eigenvalue = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues()(0);
    min_eigenvalue_over_trace = std::min(min_eigenvalue_over_trace, min_eigenvalue / S.trace());
    const Eigen::VectorXd inv_sigma = S.diagonal().cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd correlation = inv_sigma.asDiagonal() * S * inv_sigma.asDiagonal();
    const double min_correlation_eigenvalue =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(correlation, Eigen::EigenvaluesOnly).eigenvalues()(0);
    if (min_correlation_eigenvalue < min_correlation_eigenvalue_) {
      min_correlation_eigenvalue_ = min_correlation_eigenvalue;
      worst_t_s = plan_.timeline[e].t_s;
    }
    ++epochs;
  }
  double min_correlation_eigenvalue() const { return min_correlation_eigenvalue_; }

  std::size_t epochs = 0;
  double asymmetry = 0.0;                  // max |P − Pᵀ| / max P_ii
  double min_eigenvalue_over_trace = 1.0;  // of P
  double worst_t_s = 0.0;                  // where the correlation matrix is closest to singular

 private:
  const RunPlan& plan_;
  const Trajectory& truth_;
  const FusionEngine& engine_;
  NavSolution reference_;
  Measurement measurement_;  // z empty: no mean in covariance analysis
  double min_correlation_eigenvalue_ = 1.0;
};

TEST(NumericalHealth, CovarianceStaysSymmetricAndPositiveSemiDefiniteAtEveryEpoch) {
  PluginLoader loader(null_logger());
  const ResolvedScenario resolved = resolve_scenario(
      load_scenario(std::filesystem::path(PNTFUSE_CONFIG_DIR) / "ottawa_magnav.yaml",
                    {"state_blocks[0].imu=hg1700", "error_budget=false",
                     "measurements[0].active=[{from: 0, to: 1800}, {from: 3600, to: 5400}, {from: 7200, to: 9000}]"}),
      loader, null_logger());
  const Scenario& s = resolved.scenario;
  const Trajectory truth = Trajectory::load_csv(s.trajectory.file, s.trajectory.columns, s.trajectory.smoothing);
  const RunPlan plan = plan_run(resolved, truth);
  FusionEngine engine(plan.layout, plan.blocks, plan.processors, resolved.clone_strategy());
  HealthDriver driver(plan, truth, engine);
  walk_timeline(plan, engine, driver);
  std::cout << "[ info     ] " << driver.epochs << " epochs: max asymmetry " << driver.asymmetry
            << ", min eigenvalue / trace " << driver.min_eigenvalue_over_trace << ", min correlation eigenvalue "
            << driver.min_correlation_eigenvalue() << " at t = " << driver.worst_t_s << " s\n";
  EXPECT_EQ(driver.epochs, plan.epoch_times_s.size());
  EXPECT_GE(plan.epoch_times_s.back() - plan.epoch_times_s.front(), 10799.0);  // the whole 3 h flight
  EXPECT_LE(driver.asymmetry, 1e-12);
  EXPECT_GE(driver.min_eigenvalue_over_trace, -1e-12);
  EXPECT_GE(driver.min_correlation_eigenvalue(), -1e-9);
}

}  // namespace
