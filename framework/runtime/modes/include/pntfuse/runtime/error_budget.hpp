#pragma once
// Exact error budget of a linear(ized) filter: the covariance is linear in its sources (the
// initial covariance terms, each process-noise term, each sensor's R) once the gains are fixed,
//   P_s⁻ = Φ P_s Φᵀ + Qd_s,   P_s⁺ = (I − K H) P_s⁻ (I − K H)ᵀ + [s = sensor j] K R_j Kᵀ,
// so running one recursion per source with the full filter's gains K gives contributions that
// add up to the full covariance (Joseph form), e.g. Maybeck vol. 1 §6.8.
//
// Evaluation (error_budget.cpp): the recursions share Φ and the gains, so they are batched and
// deferred. Between two reads the budget only keeps Φ, the propagation's Qd terms and, per update
// j, H_j, R_j and G_j = A_m ⋯ A_{j+1} K_j (A_j = I − K_j H_j; each later update multiplies the
// earlier G by its A, an N x m_j product). The next read (covariance(s), total()) or propagate()
// forms U = A_m ⋯ A_1 = I − Σ_j G_j H_j and M = U Φ and applies, once,
//   P_s ← M P_s Mᵀ + U Qd_s Uᵀ + Σ_{j: sensor of s} G_j R_j G_jᵀ,
// with all sources side by side in one pair of products for M P_s Mᵀ, and U Qd_s Uᵀ through the
// low rank of U − I. Sources that only ever propagate (the
// initial terms) stay factored, P_s = F_s C_s F_sᵀ with F_s of the rank of their initial term.
#include <pntfuse/fusion_strategy.hpp>
#include <pntfuse/types.hpp>

#include <map>
#include <string>
#include <vector>

namespace pntfuse::runtime {

class ErrorBudget {
 public:
  // initial_terms: joint N x N split of P0 (named "<label>.<source>"); sensor_labels: one noise
  // source "<label>.noise" per measurement processor, in scenario order.
  ErrorBudget(const std::vector<NoiseTerm>& initial_terms, const std::vector<std::string>& sensor_labels);

  // Joint model with Qd_terms (split_noise). New process-noise names become sources.
  void propagate(const DiscreteDynamics& joint);
  void update(std::size_t sensor_index, const MeasurementModel& joint_model, const UpdateResult& result);

  std::size_t num_sources() const { return names_.size(); }
  const std::vector<std::string>& source_names() const { return names_; }
  // The contribution of one source and their sum. Both apply what is pending first (mutable
  // state): not to be called concurrently with each other or with propagate()/update().
  const Eigen::MatrixXd& covariance(std::size_t source) const;
  // Its diagonal (N), without forming a factored source's matrix: what a run records per epoch.
  const Eigen::VectorXd& variance(std::size_t source) const;
  Eigen::MatrixXd total() const;

 private:
  // One source: either factored (P = F C Fᵀ, F: N x r, as long as nothing is added to it) or
  // full (P itself).
  struct Source {
    bool factored = true;
    bool stale = false;  // factored: P_ not yet formed from F C Fᵀ since the last flush
    Eigen::MatrixXd F, C;
  };
  struct PendingGain {
    std::size_t source = 0;
    Eigen::MatrixXd G;  // N x m: A_m ⋯ A_{j+1} K_j
    Eigen::MatrixXd H;  // m x N
    Eigen::MatrixXd R;  // m x m
    Eigen::MatrixXd GR;  // N x m workspace: G R
  };

  std::size_t add_source(const std::string& name, const Eigen::MatrixXd& P0);
  void flush() const;
  void make_full(std::size_t source) const;
  void form(std::size_t source) const;  // P_ of a stale factored source from F C Fᵀ
  // P += U Q Uᵀ (Q symmetric) through the low rank of U = I − G_all H_all.
  void add_through_updates(Eigen::MatrixXd& P, const Eigen::MatrixXd& Q) const;
  // P_s ← X Q_s Xᵀ (Q_s = *inputs[i], P_s of sources[i]) for the listed sources, in two products
  // over all of them side by side.
  void batched_sandwich(const Eigen::MatrixXd& X, const std::vector<std::size_t>& sources,
                        const std::vector<const Eigen::MatrixXd*>& inputs) const;

  std::vector<std::string> names_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::size_t> sensor_source_;  // sensor index -> source index
  Eigen::Index n_ = 0;

  mutable std::vector<Source> sources_;
  mutable std::vector<Eigen::MatrixXd> P_;  // each source's covariance as of the last flush
  mutable std::vector<Eigen::VectorXd> variance_;  // and its diagonal

  // Pending since the last flush (the vectors keep their storage; the counts say what is used).
  mutable bool has_phi_ = false;
  mutable Eigen::MatrixXd Phi_;
  mutable std::vector<std::pair<std::size_t, Eigen::MatrixXd>> pending_qd_;  // applied through U
  mutable std::size_t num_qd_ = 0;
  mutable std::vector<PendingGain> pending_gains_;
  mutable std::size_t num_gains_ = 0;
  // Workspace.
  mutable Eigen::MatrixXd U_, M_, G_all_, H_all_, factor_stack_, factor_product_;
  mutable Eigen::MatrixXd Y_, S_, V_;  // add_through_updates: N x r, r x r, N x r
  mutable std::vector<double> horizontal_, product_, vertical_, result_;
  mutable std::vector<std::size_t> full_, factored_;
  mutable std::vector<Eigen::Index> support_rows_;
  mutable std::vector<const Eigen::MatrixXd*> inputs_;
};

}  // namespace pntfuse::runtime
