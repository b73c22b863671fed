#include <pntfuse/runtime/error_budget.hpp>

#include <pntfuse/kalman.hpp>

#include <algorithm>
#include <stdexcept>

namespace pntfuse::runtime {
namespace {

// Rows (= columns) of a symmetric matrix that hold a non-zero, or false as soon as they are more
// than `limit`.
bool support(const Eigen::MatrixXd& P, Eigen::Index limit, std::vector<Eigen::Index>& rows) {
  rows.clear();
  const Eigen::Index n = P.rows();
  for (Eigen::Index j = 0; j < P.cols(); ++j) {
    const double* col = P.data() + j * n;
    for (Eigen::Index i = 0; i < n; ++i)
      if (col[i] != 0.0) {
        if (static_cast<Eigen::Index>(rows.size()) == limit) return false;
        rows.push_back(j);
        break;
      }
  }
  return true;
}

// P (+)= W Vᵀ for thin, dense W, V (N x r).
void outer(Eigen::MatrixXd& P, const Eigen::MatrixXd& W, const Eigen::MatrixXd& V, bool add) {
  if (add) {
    P.noalias() += W * V.transpose();
  } else {
    P.noalias() = W * V.transpose();
  }
}

}  // namespace

ErrorBudget::ErrorBudget(const std::vector<NoiseTerm>& initial_terms,
                         const std::vector<std::string>& sensor_labels) {
  if (initial_terms.empty()) throw std::invalid_argument("error budget: no initial covariance terms");
  n_ = initial_terms.front().Q.rows();
  for (const NoiseTerm& term : initial_terms) add_source(term.source, term.Q);
  for (const std::string& label : sensor_labels)
    sensor_source_.push_back(add_source(label + ".noise", Eigen::MatrixXd::Zero(n_, n_)));
}

// Called with nothing pending (construction, or propagate() after its flush).
std::size_t ErrorBudget::add_source(const std::string& name, const Eigen::MatrixXd& P0) {
  std::size_t s;
  const auto it = index_.find(name);
  if (it != index_.end()) {
    s = it->second;
    form(s);
    P_[s] += P0;
    variance_[s] = P_[s].diagonal();
  } else {
    s = names_.size();
    index_.emplace(name, s);
    names_.push_back(name);
    P_.push_back(P0);
    variance_.push_back(P0.diagonal());
    sources_.emplace_back();
  }
  // Factored as P = E_J P_JJ E_Jᵀ on the rows J it touches, unless that is most of the state.
  std::vector<Eigen::Index> rows;
  Source& source = sources_[s];
  source.factored = support(P_[s], n_ / 2, rows);
  if (source.factored) {
    const Eigen::Index r = static_cast<Eigen::Index>(rows.size());
    source.F = Eigen::MatrixXd::Zero(n_, r);
    source.C.resize(r, r);
    for (Eigen::Index a = 0; a < r; ++a) {
      source.F(rows[a], a) = 1.0;
      for (Eigen::Index b = 0; b < r; ++b) source.C(a, b) = P_[s](rows[a], rows[b]);
    }
  } else {
    source.F.resize(0, 0);
    source.C.resize(0, 0);
  }
  return s;
}

void ErrorBudget::propagate(const DiscreteDynamics& joint) {
  flush();
  Phi_ = joint.Phi;
  has_phi_ = true;
  for (const NoiseTerm& term : joint.Qd_terms) {
    const auto it = index_.find(term.source);
    const std::size_t s =
        it == index_.end() ? add_source(term.source, Eigen::MatrixXd::Zero(n_, n_)) : it->second;
    if (num_qd_ == pending_qd_.size()) pending_qd_.emplace_back();
    pending_qd_[num_qd_].first = s;
    pending_qd_[num_qd_++].second = term.Q;
  }
}

void ErrorBudget::update(std::size_t sensor_index, const MeasurementModel& joint_model,
                         const UpdateResult& result) {
  const std::size_t source = sensor_source_.at(sensor_index);
  const Eigen::MatrixXd& K = result.K;
  const Eigen::MatrixXd& H = joint_model.H;
  // The earlier gains of this cycle: G ← (I − K H) G.
  for (std::size_t i = 0; i < num_gains_; ++i) {
    Eigen::MatrixXd& G = pending_gains_[i].G;
    const Eigen::MatrixXd HG = H.lazyProduct(G);
    G.noalias() -= K.lazyProduct(HG);
  }
  if (num_gains_ == pending_gains_.size()) pending_gains_.emplace_back();
  PendingGain& g = pending_gains_[num_gains_++];
  g.source = source;
  g.G = K;
  g.H = H;
  g.R = joint_model.R;
}

void ErrorBudget::batched_sandwich(const Eigen::MatrixXd& X, const std::vector<std::size_t>& sources,
                                   const std::vector<const Eigen::MatrixXd*>& inputs) const {
  const Eigen::Index n = n_, k = static_cast<Eigen::Index>(sources.size());
  if (k == 0) return;
  // [X Q_1 … X Q_k] = X [Q_1 … Q_k], restacked vertically, then · Xᵀ: X Q_i Xᵀ in row block i.
  // Workspaces only grow; the restacking copies whole columns (contiguous in both layouts).
  const std::size_t size = static_cast<std::size_t>(n * n * k);
  for (std::vector<double>* w : {&horizontal_, &product_, &vertical_, &result_})
    if (w->size() < size) w->resize(size);
  Eigen::Map<Eigen::MatrixXd> H(horizontal_.data(), n, n * k), XH(product_.data(), n, n * k);
  Eigen::Map<Eigen::MatrixXd> V(vertical_.data(), n * k, n), R(result_.data(), n * k, n);
  for (Eigen::Index i = 0; i < k; ++i)
    std::copy_n(inputs[static_cast<std::size_t>(i)]->data(), n * n, H.data() + i * n * n);
  XH.noalias() = X * H;
  for (Eigen::Index i = 0; i < k; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      std::copy_n(XH.data() + (i * n + j) * n, n, V.data() + j * n * k + i * n);
  R.noalias() = V * X.transpose();
  for (Eigen::Index i = 0; i < k; ++i) {
    double* P = P_[sources[static_cast<std::size_t>(i)]].data();
    for (Eigen::Index j = 0; j < n; ++j) std::copy_n(R.data() + j * n * k + i * n, n, P + j * n);
  }
}

// U = I − G H with G = [G_1 … G_m] (N x r) and H = [H_1; …; H_m] (r x N), r the measurement
// rows of the cycle; with Y = Q Hᵀ (Q symmetric, so Yᵀ = H Q), S = H Y and V = Y − G Sᵀ/2,
//   U Q Uᵀ = Q − G Yᵀ − Y Gᵀ + G S Gᵀ = Q − G Vᵀ − V Gᵀ,
// 4 N² r + O(N r²) multiply-adds (Hᵀ's zeros skipped) instead of the sandwich's 4 N³.
void ErrorBudget::add_through_updates(Eigen::MatrixXd& P, const Eigen::MatrixXd& Q) const {
  product_transposed(Q, H_all_, Y_);  // over the non-zeros of H
  S_.noalias() = H_all_.lazyProduct(Y_);
  V_ = Y_;
  V_.noalias() -= 0.5 * G_all_ * S_.transpose();
  P += Q;
  P.noalias() -= G_all_ * V_.transpose();
  P.noalias() -= V_ * G_all_.transpose();
}

void ErrorBudget::make_full(std::size_t s) const {
  Source& source = sources_[s];
  if (!source.factored) return;
  if (source.F.cols() > 0) outer(P_[s], source.F * source.C, source.F, false);
  source.factored = false;
  source.stale = false;
  source.F.resize(0, 0);
  source.C.resize(0, 0);
}

void ErrorBudget::flush() const {
  const bool has_update = num_gains_ > 0;
  if (!has_phi_ && !has_update) return;
  // U = A_m ⋯ A_1 = I − Σ_j G_j H_j (by induction: A U' = I − K H − Σ_{j<m} (A G_j) H_j), and
  // M = U Φ: everything that multiplies the covariances since the last flush.
  if (has_update) {
    Eigen::Index rows = 0;
    for (std::size_t i = 0; i < num_gains_; ++i) rows += pending_gains_[i].H.rows();
    G_all_.resize(n_, rows);
    H_all_.resize(rows, n_);
    rows = 0;
    for (std::size_t i = 0; i < num_gains_; ++i) {
      const Eigen::Index m = pending_gains_[i].H.rows();
      G_all_.middleCols(rows, m) = pending_gains_[i].G;
      H_all_.middleRows(rows, m) = pending_gains_[i].H;
      rows += m;
    }
    U_.noalias() = -G_all_ * H_all_;
    U_.diagonal().array() += 1.0;
    if (has_phi_) M_.noalias() = U_ * Phi_;
  }
  const Eigen::MatrixXd& M = has_update ? (has_phi_ ? M_ : U_) : Phi_;

  // Full sources: P ← M P Mᵀ, all in one pair of products.
  full_.clear();
  factored_.clear();
  inputs_.clear();
  Eigen::Index factor_columns = 0;
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    if (!sources_[s].factored) {
      full_.push_back(s);
      inputs_.push_back(&P_[s]);
    } else if (sources_[s].F.cols() > 0) {
      factored_.push_back(s);
      factor_columns += sources_[s].F.cols();
    }
  }
  batched_sandwich(M, full_, inputs_);
  // Factored sources: F ← M F, side by side.
  if (!factored_.empty()) {
    factor_stack_.resize(n_, factor_columns);
    Eigen::Index c = 0;
    for (std::size_t s : factored_) {
      factor_stack_.middleCols(c, sources_[s].F.cols()) = sources_[s].F;
      c += sources_[s].F.cols();
    }
    factor_product_.noalias() = M * factor_stack_;
    c = 0;
    for (std::size_t s : factored_) {
      sources_[s].F = factor_product_.middleCols(c, sources_[s].F.cols());
      c += sources_[s].F.cols();
    }
  }

  // Process noise of the propagation, through the updates that followed: P += U Qd Uᵀ. A term
  // on few states (a scalar FOGM drive) directly as U_J Q_JJ U_Jᵀ, the others through the low
  // rank of U (add_through_updates).
  for (std::size_t i = 0; i < num_qd_; ++i) {
    const auto& [s, Q] = pending_qd_[i];
    make_full(s);
    if (!has_update) {
      P_[s] += Q;
      continue;
    }
    std::vector<Eigen::Index>& rows = support_rows_;
    if (!support(Q, n_ / 2, rows)) {
      add_through_updates(P_[s], Q);
      continue;
    }
    const Eigen::Index r = static_cast<Eigen::Index>(rows.size());
    Eigen::MatrixXd UJ(n_, r), QJ(r, r);
    for (Eigen::Index a = 0; a < r; ++a) {
      UJ.col(a) = U_.col(rows[a]);
      for (Eigen::Index b = 0; b < r; ++b) QJ(a, b) = Q(rows[a], rows[b]);
    }
    outer(P_[s], UJ.lazyProduct(QJ), UJ, true);
  }

  // Sensor noise: P_j += G_j R_j G_jᵀ.
  for (std::size_t i = 0; i < num_gains_; ++i) {
    PendingGain& g = pending_gains_[i];
    make_full(g.source);
    g.GR.noalias() = g.G * g.R;
    outer(P_[g.source], g.GR, g.G, true);
  }

  // Variances; a factored source's P = F C Fᵀ is formed only when covariance() asks for it.
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    Source& source = sources_[s];
    Eigen::VectorXd& d = variance_[s];
    if (!source.factored) {
      d = P_[s].diagonal();
      continue;
    }
    source.stale = true;
    d.setZero(n_);
    const Eigen::MatrixXd& F = source.F;
    const Eigen::MatrixXd& C = source.C;
    for (Eigen::Index a = 0; a < F.cols(); ++a)
      for (Eigen::Index b = 0; b < F.cols(); ++b)
        for (Eigen::Index i = 0; i < n_; ++i) d[i] += F(i, a) * C(a, b) * F(i, b);
  }

  has_phi_ = false;
  num_qd_ = 0;
  num_gains_ = 0;
}

void ErrorBudget::form(std::size_t s) const {
  Source& source = sources_[s];
  if (!source.stale) return;
  outer(P_[s], source.F * source.C, source.F, false);
  source.stale = false;
}

const Eigen::MatrixXd& ErrorBudget::covariance(std::size_t source) const {
  flush();
  form(source);
  return P_.at(source);
}

const Eigen::VectorXd& ErrorBudget::variance(std::size_t source) const {
  flush();
  return variance_.at(source);
}

Eigen::MatrixXd ErrorBudget::total() const {
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(n_, n_);
  for (std::size_t s = 0; s < P_.size(); ++s) sum += covariance(s);
  return sum;
}

}  // namespace pntfuse::runtime
