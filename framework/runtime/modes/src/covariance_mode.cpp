#include <pntfuse/runtime/augmented_covariance.hpp>
#include <pntfuse/runtime/covariance_mode.hpp>
#include <pntfuse/runtime/error_budget.hpp>
#include <pntfuse/runtime/rts_smoother.hpp>

#include "budget_pipeline.hpp"
#include "timeline_walker.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace pntfuse::runtime {

namespace {

// Linearizes about the truth: at mid-interval for propagation (see docs/covariance-mode.md),
// at the event for updates; no measurement values (z empty).
class CovarianceDriver {
 public:
  CovarianceDriver(const RunPlan& plan, const Trajectory& truth, FusionEngine& engine, bool error_budget,
                   BudgetThread budget_thread, const CovarianceObserver& observer, CovarianceResult& result)
      : plan_(plan), truth_(truth), engine_(engine), observer_(observer), result_(result) {
    if (plan.truth_model) {
      const TruthModelPlan& world = *plan.truth_model;
      world_engine_.emplace(world.layout, world.blocks, world.processors, plan.scenario->clone_strategy());
      std::vector<std::string> sensor_labels;
      for (const MeasurementEntry& m : plan.scenario->scenario.measurements) sensor_labels.push_back(m.label);
      by_source_ = error_budget;
      augmented_.emplace(world_engine_->initial_covariance_terms(), world.truth_index, sensor_labels, error_budget);
      for (Eigen::Index i : world.truth_only) result_.truth_only_names.push_back(world.layout->state_names()[i]);
      result_.filter_sigma.resize(result_.sigma.rows(), result_.sigma.cols());
      result_.truth_only_sigma.resize(result_.sigma.rows(), static_cast<Eigen::Index>(world.truth_only.size()));
      world_touched_.resize(world.processors.size());
      for (std::size_t p = 0; p < world.processors.size(); ++p)
        world_touched_[p].setZero(world.layout->processors()[p].n_touched);
    } else if (error_budget) {
      std::vector<std::string> sensor_labels;
      for (const MeasurementEntry& m : plan.scenario->scenario.measurements) sensor_labels.push_back(m.label);
      budget_.emplace(engine.initial_covariance_terms(), sensor_labels);
      // On its own thread the recursions of the 15-odd sources (costlier than the filter) run
      // beside it; on the caller's, the pipeline is bypassed.
      if (budget_thread == BudgetThread::own)
        budget_pipeline_.emplace(*budget_, [this](Eigen::Index row) { record_budget_epoch(row); });
    }
    if (plan.scenario->scenario.fusion.rts_smoother) smoother_.emplace(engine.num_states(), false);
  }

  bool split_noise() const { return budget_.has_value(); }
  const Eigen::MatrixXd& final_covariance() const {
    return augmented_ ? augmented_->actual_covariance() : engine_.strategy().covariance();
  }
  std::string run_name() const { return ""; }

  const NavSolution& propagation_reference(std::size_t, double t_from_s, double t_to_s) {
    mid_reference_ = truth_.at(0.5 * (t_from_s + t_to_s));
    t_from_s_ = t_from_s;
    t_to_s_ = t_to_s;
    return mid_reference_;
  }
  void propagated(std::size_t, const DiscreteDynamics& joint) {
    if (budget_pipeline_) {
      budget_pipeline_->propagate(joint);
    } else if (budget_) {
      budget_->propagate(joint);
    }
    if (augmented_)
      augmented_->propagate(world_engine_->joint_dynamics(mid_reference_, t_from_s_, t_to_s_, by_source_), joint);
    if (smoother_) smoother_->predicted(joint.Phi, engine_.strategy().estimate(), engine_.strategy().covariance());
  }
  const NavSolution& update_reference(std::size_t e) {
    if (reference_event_ != e) {
      reference_ = truth_.at(plan_.timeline[e].t_s);
      reference_event_ = e;
    }
    return reference_;
  }
  const Measurement* measurement(std::size_t e, std::size_t) {
    measurement_.t_s = plan_.timeline[e].t_s;
    event_ = e;
    return &measurement_;
  }
  void updated(std::size_t i, const FusionEngine::Update& update) {
    if (budget_pipeline_) {
      budget_pipeline_->update(i, update.joint_model, update.result);
    } else if (budget_) {
      budget_->update(i, update.joint_model, update.result);
    }
    if (!augmented_) return;
    const MeasurementModel* world =
        world_engine_->joint_model(i, measurement_, update_reference(event_), world_touched_[i]);
    if (!world)
      throw std::runtime_error("truth vs design: at t = " + std::to_string(measurement_.t_s) + " s the world's '" +
                               plan_.scenario->scenario.measurements[i].label +
                               "' has no measurement where the design's has one (e.g. off the map)");
    augmented_->update(i, *world, update.joint_model, update.result);
  }
  void updates_done(std::size_t, bool) {
    if (smoother_) smoother_->filtered(engine_.strategy().estimate(), engine_.strategy().covariance());
  }

  void epoch(Eigen::Index row, std::size_t e) {
    const Eigen::MatrixXd& filter_P = engine_.strategy().covariance();
    const Eigen::MatrixXd& P = augmented_ ? augmented_->actual_covariance() : filter_P;
    if (smoother_) smoother_->mark_output();
    result_.sigma.row(row) = P.diagonal().cwiseMax(0.0).cwiseSqrt().transpose();
    if (result_.horizontal.recorded()) result_.horizontal.record(row, P, update_reference(e));
    if (observer_) observer_(plan_.timeline[e].t_s, P);
    if (augmented_) {
      if (!P.diagonal().allFinite() || P.diagonal().minCoeff() < -1e-12 * (1.0 + P.diagonal().cwiseAbs().maxCoeff()))
        throw NumericalBreakdown("truth vs design: numerical breakdown at t = " + std::to_string(plan_.timeline[e].t_s) +
                                     " s: the actual covariance has non-finite or negative variances",
                                 plan_.timeline[e].t_s);
      result_.filter_sigma.row(row) = filter_P.diagonal().cwiseMax(0.0).cwiseSqrt().transpose();
      const std::vector<Eigen::Index>& only = plan_.truth_model->truth_only;
      if (!only.empty()) {
        const Eigen::MatrixXd P_t = augmented_->truth_covariance();
        for (std::size_t k = 0; k < only.size(); ++k)
          result_.truth_only_sigma(row, static_cast<Eigen::Index>(k)) = std::sqrt(std::max(0.0, P_t(only[k], only[k])));
      }
      if (by_source_) record_budget(row, augmented_->num_sources(), [&](std::size_t s) {
        return augmented_->actual_variance(s);
      });
      return;
    }
    if (budget_pipeline_) {
      budget_pipeline_->epoch(row);
    } else if (budget_) {
      record_budget_epoch(row);
    }
  }
  // After the walk: the budget's thread done (its error, if any, rethrown here).
  void finish() {
    if (budget_pipeline_) budget_pipeline_->finish();
  }

  std::vector<std::string> budget_sources() const {
    if (augmented_) return by_source_ ? augmented_->source_names() : std::vector<std::string>{};
    return budget_ ? budget_->source_names() : std::vector<std::string>{};
  }
  const std::optional<RtsSmoother>& smoother() const { return smoother_; }

 private:
  static constexpr std::size_t kNoEvent = static_cast<std::size_t>(-1);
  const RunPlan& plan_;
  const Trajectory& truth_;
  FusionEngine& engine_;
  const CovarianceObserver& observer_;
  CovarianceResult& result_;
  void record_budget_epoch(Eigen::Index row) {
    record_budget(row, budget_->num_sources(), [&](std::size_t s) { return budget_->variance(s); });
  }
  template <class Variance>
  void record_budget(Eigen::Index row, std::size_t sources, const Variance& variance) {
    if (result_.budget_variance.size() < sources) {
      // Process-noise sources appear with the first propagation that has them: zero before.
      result_.budget_variance.resize(sources, Eigen::MatrixXd::Zero(result_.sigma.rows(), result_.sigma.cols()));
    }
    for (std::size_t s = 0; s < sources; ++s) result_.budget_variance[s].row(row) = variance(s).transpose();
  }

  std::optional<ErrorBudget> budget_;
  std::optional<BudgetPipeline> budget_pipeline_;  // feeds budget_ (declared after it: joined first)
  // With a `truth:` section: the world's engine (models only) and the augmented recursion.
  std::optional<FusionEngine> world_engine_;
  std::optional<AugmentedCovariance> augmented_;
  bool by_source_ = false;
  std::vector<Eigen::VectorXd> world_touched_;  // per processor: zero (no mean in covariance mode)
  double t_from_s_ = 0.0, t_to_s_ = 0.0;
  std::size_t event_ = 0;
  std::optional<RtsSmoother> smoother_;
  NavSolution mid_reference_;
  NavSolution reference_;  // truth at event reference_event_
  std::size_t reference_event_ = kNoEvent;
  Measurement measurement_;  // z empty: covariance mode carries no mean
};

}  // namespace

CovarianceResult run_covariance_analysis(const RunPlan& plan, const Trajectory& truth, bool error_budget,
                                         const CovarianceObserver& observer, BudgetThread budget_thread) {
  FusionEngine engine(plan.layout, plan.blocks, plan.processors, plan.scenario->clone_strategy());
  CovarianceResult result;
  result.state_names = plan.layout->state_names();
  result.t_s = plan.epoch_times_s;
  result.sigma.resize(static_cast<Eigen::Index>(plan.epoch_times_s.size()), plan.layout->num_states());
  result.horizontal = HorizontalCovariance::for_states(result.state_names, result.t_s.size());
  CovarianceDriver driver(plan, truth, engine, error_budget, budget_thread, observer, result);
  result.counts = walk_timeline(plan, engine, driver);
  driver.finish();
  result.final_covariance = driver.final_covariance();
  result.budget_sources = driver.budget_sources();
  if (driver.smoother()) result.smoothed_sigma = driver.smoother()->smooth().sigma;
  return result;
}

CovarianceResult run_covariance_analysis(const ResolvedScenario& scenario, const Trajectory& truth,
                                         bool error_budget) {
  return run_covariance_analysis(plan_run(scenario, truth), truth, error_budget);
}

}  // namespace pntfuse::runtime
