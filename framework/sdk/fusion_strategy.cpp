// FusionStrategy's non-virtual interface (sizes in, checked state out) and the Kalman algebra
// of kalman.hpp.
#include <pntfuse/fusion_strategy.hpp>
#include <pntfuse/kalman.hpp>

#include <Eigen/Eigenvalues>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace pntfuse {

namespace {

std::string shape(const Eigen::MatrixXd& M) {
  return std::to_string(M.rows()) + " x " + std::to_string(M.cols());
}

double max_abs(const Eigen::MatrixXd& M) { return M.size() ? M.cwiseAbs().maxCoeff() : 0.0; }

std::string square(Eigen::Index n) { return std::to_string(n) + " x " + std::to_string(n); }

double min_eigenvalue(const Eigen::MatrixXd& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

// `what` and `what_suffix` name M (the message is built only on failure: this runs every update).
template <class Derived>
void require_finite(const Eigen::MatrixBase<Derived>& M, const char* what, const char* what_suffix, const char* kept) {
  if (!M.allFinite())
    throw std::runtime_error(std::string("numerical breakdown: ") + what + what_suffix +
                             " has non-finite entries (NaN or Inf); the " + kept + " was left unchanged");
}

// Φ and Qd must be n x n.
void check_dynamics(const DiscreteDynamics& joint, Eigen::Index n) {
  if (joint.Phi.rows() != n || joint.Phi.cols() != n || joint.Qd.rows() != n || joint.Qd.cols() != n)
    throw std::invalid_argument("propagate: Phi is " + shape(joint.Phi) + " and Qd " +
                                shape(joint.Qd) + ", expected " + square(n));
}

// H must be m x n (m >= 1), R m x m; z empty or m with h m; h empty or m.
void check_model(const MeasurementModel& joint, Eigen::Index n) {
  const Eigen::Index m = joint.H.rows();
  if (m == 0 || joint.H.cols() != n)
    throw std::invalid_argument("update: H is " + shape(joint.H) + ", expected m x " +
                                std::to_string(n) + " with m >= 1");
  if (joint.R.rows() != m || joint.R.cols() != m)
    throw std::invalid_argument("update: R is " + shape(joint.R) + ", expected " + square(m));
  if (joint.z.size() != 0 && (joint.z.size() != m || joint.h.size() != m))
    throw std::invalid_argument("update: z has " + std::to_string(joint.z.size()) + " and h " +
                                std::to_string(joint.h.size()) + " entries, expected " +
                                std::to_string(m));
  if (joint.h.size() != 0 && joint.h.size() != m)
    throw std::invalid_argument("update: h has " + std::to_string(joint.h.size()) +
                                " entries, expected " + std::to_string(m));
}

bool is_diagonal(const Eigen::MatrixXd& M) {
  for (Eigen::Index c = 0; c < M.cols(); ++c)
    for (Eigen::Index r = 0; r < M.rows(); ++r)
      if (r != c && M(r, c) != 0.0) return false;
  return true;
}

// Throws unless R is finite and positive semi-definite (with its smallest eigenvalue). A diagonal
// R (every built-in sensor's) is decided from its diagonal, without a factorization.
void require_noise_covariance(const Eigen::MatrixXd& R) {
  require_finite(R, "measurement noise covariance R", "", "state");
  if (is_diagonal(R) && (R.diagonal().array() >= 0.0).all()) return;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(R);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
    std::ostringstream msg;
    msg << "numerical breakdown: measurement noise covariance R is not positive semi-definite "
           "(smallest eigenvalue "
        << min_eigenvalue(R) << ")";
    throw std::runtime_error(msg.str());
  }
}

// What a strategy hands back must be of the promised size (a bug in the strategy otherwise).
void require_shape(const Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols, const std::string& what) {
  if (M.rows() != rows || M.cols() != cols)
    throw std::logic_error("the strategy returned " + what + " of " + shape(M) + ", expected " +
                           std::to_string(rows) + " x " + std::to_string(cols));
}

}  // namespace

FusionStrategy::~FusionStrategy() = default;

FusionStrategy::FusionStrategy(const FusionStrategy& other) : Plugin() { attach(other.context()); }

void FusionStrategy::add_block(const std::string& label, const Eigen::VectorXd& x0,
                               const Eigen::MatrixXd& P0) {
  if (std::find(labels_.begin(), labels_.end(), label) != labels_.end())
    throw std::invalid_argument("block '" + label + "' is already in the filter");
  if (P0.rows() != x0.size() || P0.cols() != x0.size())
    throw std::invalid_argument("block '" + label + "': P0 is not " + square(x0.size()));
  if (!x0.allFinite() || !P0.allFinite() || !is_symmetric(P0))
    throw std::invalid_argument("block '" + label + "': x0 and P0 must be finite, P0 symmetric");
  const Eigen::Index n = x_.size();
  const Eigen::Index m = x0.size();
  Eigen::VectorXd x(n + m);
  x << x_, x0;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n + m, n + m);
  P.topLeftCorner(n, n) = P_;
  P.bottomRightCorner(m, m) = P0;
  x_ = std::move(x);
  P_ = std::move(P);
  P_max_abs_ = max_abs(P_);
  labels_.push_back(label);
  sizes_.push_back(static_cast<int>(m));
}

void FusionStrategy::remove_block(const std::string& label) {
  const int offset = block_offset(label);
  const int size = block_size(label);
  const int n = num_states();
  std::vector<int> keep;
  for (int i = 0; i < n; ++i)
    if (i < offset || i >= offset + size) keep.push_back(i);
  Eigen::VectorXd x(keep.size());
  Eigen::MatrixXd P(keep.size(), keep.size());
  for (std::size_t r = 0; r < keep.size(); ++r) {
    x(r) = x_(keep[r]);
    for (std::size_t c = 0; c < keep.size(); ++c) P(r, c) = P_(keep[r], keep[c]);
  }
  x_ = std::move(x);
  P_ = std::move(P);
  P_max_abs_ = max_abs(P_);
  const auto it = std::find(labels_.begin(), labels_.end(), label);
  sizes_.erase(sizes_.begin() + (it - labels_.begin()));
  labels_.erase(it);
}

int FusionStrategy::block_offset(const std::string& label) const {
  int offset = 0;
  for (std::size_t i = 0; i < labels_.size(); ++i) {
    if (labels_[i] == label) return offset;
    offset += sizes_[i];
  }
  throw std::out_of_range("no block '" + label + "' in the filter");
}

int FusionStrategy::block_size(const std::string& label) const {
  for (std::size_t i = 0; i < labels_.size(); ++i)
    if (labels_[i] == label) return sizes_[i];
  throw std::out_of_range("no block '" + label + "' in the filter");
}

void FusionStrategy::set_estimate(const Eigen::VectorXd& x) {
  if (x.size() != x_.size()) throw std::invalid_argument("set_estimate: wrong size");
  if (!x.allFinite()) throw std::invalid_argument("set_estimate: non-finite entries");
  x_ = x;
}

void FusionStrategy::set_covariance(const Eigen::MatrixXd& P) {
  if (P.rows() != x_.size() || P.cols() != x_.size())
    throw std::invalid_argument("set_covariance: wrong size");
  if (!P.allFinite() || !is_symmetric(P))
    throw std::invalid_argument("set_covariance: expected a finite symmetric matrix");
  P_ = P;
  P_max_abs_ = max_abs(P_);
}

void FusionStrategy::propagate(const DiscreteDynamics& joint) {
  check_dynamics(joint, x_.size());
  do_propagate(joint, x_, P_, x_out_, P_out_);
  commit(true, "propagated");
}

void FusionStrategy::update(const MeasurementModel& joint, UpdateResult& out) {
  compute_update(joint, out);
  commit(joint.z.size() != 0, "updated");
}

bool FusionStrategy::update(const MeasurementModel& joint, UpdateResult& out, InnovationGate& gate) {
  compute_update(joint, out);
  if (joint.z.size() != 0) {
    factor_innovation(out.S, gate.S_factor);
    gate.S_inv_innovation = out.innovation;
    gate.S_factor.solveInPlace(gate.S_inv_innovation);
    gate.nis = out.innovation.dot(gate.S_inv_innovation);
    if (!(gate.nis <= gate.nis_threshold)) return false;
  }
  commit(joint.z.size() != 0, "updated");
  return true;
}

void FusionStrategy::compute_update(const MeasurementModel& joint, UpdateResult& out) {
  const Eigen::Index n = x_.size();
  check_model(joint, n);
  require_noise_covariance(joint.R);
  if (joint.z.size() == 0) out.innovation.resize(0);
  do_update(joint, x_, P_, x_out_, P_out_, out);
  const Eigen::Index m = joint.H.rows();
  if (out.K.rows() != n || out.K.cols() != m) require_shape(out.K, n, m, "a gain K");
  if (out.S.rows() != m || out.S.cols() != m) require_shape(out.S, m, m, "an innovation covariance S");
  const Eigen::Index innovations = joint.z.size() ? m : 0;
  if (out.innovation.size() != innovations) require_shape(out.innovation, innovations, 1, "an innovation");
}

// One pass over a square column-major M: its largest |entry|, whether all are finite, and its
// largest asymmetry max |M_rc − M_cr|; with Symmetrize, M ← (M + Mᵀ)/2 in place. With SSE2 the
// off-diagonal 2x2 blocks go in pairs of packets, the upper one transposed in registers: the
// same 0.5·(a + b) per entry as the scalar loop (addition commutes), several times fewer
// instructions than separate passes on the 16 states of a typical run; this runs after every
// propagation and update, and on every Qd and R a plugin hands over.
namespace {
struct SymmetryMeasure {
  double max_abs = 0.0;
  double max_asymmetry = 0.0;
  bool finite = true;
};

template <bool Symmetrize>
SymmetryMeasure measure_symmetry(const Eigen::MatrixXd& M_in) {
  const Eigen::Index n = M_in.rows();
  double* m = const_cast<double*>(M_in.data());  // written only with Symmetrize (non-const caller)
  SymmetryMeasure out;
  const auto entry = [&](double a) {
    out.finite = out.finite && std::isfinite(a);
    out.max_abs = std::max(out.max_abs, std::abs(a));
  };
  const auto pair = [&](Eigen::Index r, Eigen::Index c) {  // r > c
    const double a = m[r + c * n], b = m[c + r * n];
    entry(a);
    entry(b);
    out.max_asymmetry = std::max(out.max_asymmetry, std::abs(a - b));
    if constexpr (Symmetrize) m[r + c * n] = m[c + r * n] = 0.5 * (a + b);
  };
  Eigen::Index even = 0;
#if defined(__SSE2__)
  even = n - n % 2;
  const __m128d half = _mm_set1_pd(0.5), sign = _mm_set1_pd(-0.0);
  const __m128d largest = _mm_set1_pd(std::numeric_limits<double>::max());
  __m128d asym2 = _mm_setzero_pd(), abs2 = _mm_setzero_pd(), bad2 = _mm_setzero_pd();
  const auto absorb = [&](__m128d v) {
    const __m128d a = _mm_andnot_pd(sign, v);
    bad2 = _mm_or_pd(bad2, _mm_cmpnle_pd(a, largest));  // NaN (unordered) or ±Inf
    abs2 = _mm_max_pd(abs2, a);
  };
  for (Eigen::Index c = 0; c < even; c += 2) {
    entry(m[c + c * n]);
    entry(m[c + 1 + (c + 1) * n]);
    pair(c + 1, c);  // inside the diagonal block
    for (Eigen::Index r = c + 2; r < even; r += 2) {
      // Lower block rows r, r+1 of columns c, c+1; upper block rows c, c+1 of columns r, r+1.
      double* lo0 = m + r + c * n;
      double* lo1 = lo0 + n;
      double* up0 = m + c + r * n;
      double* up1 = up0 + n;
      const __m128d l0 = _mm_loadu_pd(lo0), l1 = _mm_loadu_pd(lo1);
      const __m128d u0 = _mm_loadu_pd(up0), u1 = _mm_loadu_pd(up1);
      const __m128d t0 = _mm_unpacklo_pd(u0, u1), t1 = _mm_unpackhi_pd(u0, u1);  // upperᵀ columns
      absorb(l0);
      absorb(l1);
      absorb(t0);
      absorb(t1);
      asym2 = _mm_max_pd(asym2, _mm_andnot_pd(sign, _mm_sub_pd(l0, t0)));
      asym2 = _mm_max_pd(asym2, _mm_andnot_pd(sign, _mm_sub_pd(l1, t1)));
      if constexpr (Symmetrize) {
        const __m128d s0 = _mm_mul_pd(half, _mm_add_pd(l0, t0)), s1 = _mm_mul_pd(half, _mm_add_pd(l1, t1));
        _mm_storeu_pd(lo0, s0);
        _mm_storeu_pd(lo1, s1);
        _mm_storeu_pd(up0, _mm_unpacklo_pd(s0, s1));
        _mm_storeu_pd(up1, _mm_unpackhi_pd(s0, s1));
      }
    }
  }
  alignas(16) double lanes[2];
  _mm_store_pd(lanes, asym2);
  out.max_asymmetry = std::max({out.max_asymmetry, lanes[0], lanes[1]});
  _mm_store_pd(lanes, abs2);
  out.max_abs = std::max({out.max_abs, lanes[0], lanes[1]});
  out.finite = out.finite && _mm_movemask_pd(bad2) == 0;
  for (Eigen::Index c = 0; c < even; ++c)
    for (Eigen::Index r = even; r < n; ++r) pair(r, c);
#endif
  for (Eigen::Index c = even; c < n; ++c) {
    entry(m[c + c * n]);
    for (Eigen::Index r = c + 1; r < n; ++r) pair(r, c);
  }
  // A NaN makes max_abs and max_asymmetry meaningless (max drops it): callers check `finite`.
  return out;
}
}  // namespace

// P_out finite and its largest entry, then symmetric up to the rounding of the strategy's
// products (which scales with the covariance they started from, P_max_abs_), symmetrized in
// place: one pass (measure_symmetry).
void FusionStrategy::commit(bool with_estimate, const char* what) {
  const Eigen::Index n = x_.size();
  if (with_estimate) {
    if (x_out_.size() != n) require_shape(x_out_, n, 1, std::string("a ") + what + " estimate");
    require_finite(x_out_, what, " estimate", "estimate");
  }
  if (P_out_.rows() != n || P_out_.cols() != n) require_shape(P_out_, n, n, std::string("a ") + what + " covariance");
  const SymmetryMeasure measure = measure_symmetry<true>(P_out_);
  if (!measure.finite) require_finite(P_out_, what, " covariance", "covariance");
  if (measure.max_asymmetry > 1e-9 * std::max(P_max_abs_, measure.max_abs))
    throw std::logic_error(std::string("the strategy returned a ") + what + " covariance that is not symmetric");
  if (with_estimate) x_.swap(x_out_);
  P_.swap(P_out_);
  P_max_abs_ = measure.max_abs;
}

std::unique_ptr<FusionStrategy> FusionStrategy::clone() const {
  std::unique_ptr<FusionStrategy> copy = do_clone();
  if (!copy || copy->num_states() != 0)
    throw std::logic_error("fusion strategy '" + label() + "': clone() must return a new instance with no states");
  return copy;
}

namespace {

// out(:, j) += α Σ_k A(:, k) B(j, k) over the non-zero B(j, k). The non-zeros of a row of B
// are gathered first (in segments of kGather); then each chunk of 16 rows of out(:, j) is
// summed in registers over all of them and stored once.
#if defined(__SSE2__)
// o(0:16) += Σ_t value[t] column[t](0:16), written out: left to itself GCC vectorizes across the
// non-zeros (gathers) instead of down the rows.
inline void accumulate_16_rows(double* o, const double* const* column, const double* value, int count,
                               Eigen::Index row) {
  __m128d r0 = _mm_loadu_pd(o), r1 = _mm_loadu_pd(o + 2), r2 = _mm_loadu_pd(o + 4), r3 = _mm_loadu_pd(o + 6);
  __m128d r4 = _mm_loadu_pd(o + 8), r5 = _mm_loadu_pd(o + 10), r6 = _mm_loadu_pd(o + 12), r7 = _mm_loadu_pd(o + 14);
  for (int t = 0; t < count; ++t) {
    const __m128d v = _mm_set1_pd(value[t]);
    const double* c = column[t] + row;
    r0 = _mm_add_pd(r0, _mm_mul_pd(v, _mm_loadu_pd(c)));
    r1 = _mm_add_pd(r1, _mm_mul_pd(v, _mm_loadu_pd(c + 2)));
    r2 = _mm_add_pd(r2, _mm_mul_pd(v, _mm_loadu_pd(c + 4)));
    r3 = _mm_add_pd(r3, _mm_mul_pd(v, _mm_loadu_pd(c + 6)));
    r4 = _mm_add_pd(r4, _mm_mul_pd(v, _mm_loadu_pd(c + 8)));
    r5 = _mm_add_pd(r5, _mm_mul_pd(v, _mm_loadu_pd(c + 10)));
    r6 = _mm_add_pd(r6, _mm_mul_pd(v, _mm_loadu_pd(c + 12)));
    r7 = _mm_add_pd(r7, _mm_mul_pd(v, _mm_loadu_pd(c + 14)));
  }
  _mm_storeu_pd(o, r0);
  _mm_storeu_pd(o + 2, r1);
  _mm_storeu_pd(o + 4, r2);
  _mm_storeu_pd(o + 6, r3);
  _mm_storeu_pd(o + 8, r4);
  _mm_storeu_pd(o + 10, r5);
  _mm_storeu_pd(o + 12, r6);
  _mm_storeu_pd(o + 14, r7);
}
#endif

void accumulate_product_transposed(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double alpha,
                                   Eigen::MatrixXd& out) {
  constexpr Eigen::Index kGather = 64;
  const Eigen::Index n = A.rows(), depth = A.cols(), m = B.rows();
  const double* a = A.data();
  const double* b = B.data();
  const double* column[kGather];
  double value[kGather];
  for (Eigen::Index j = 0; j < m; ++j) {
    double* o = out.data() + j * n;
    for (Eigen::Index k0 = 0; k0 < depth; k0 += kGather) {
      int count = 0;
      for (Eigen::Index k = k0; k < std::min(depth, k0 + kGather); ++k) {
        // Branch-free compaction (zero patterns vary row to row: a branch mispredicts often).
        const double v = b[j + k * m];
        column[count] = a + k * n;
        value[count] = alpha * v;
        count += v != 0.0;  // NaN is kept
      }
      Eigen::Index i = 0;
#if defined(__SSE2__)
      for (; i + 16 <= n; i += 16) accumulate_16_rows(o + i, column, value, count, i);
#endif
      for (; i < n; ++i) {
        double acc = o[i];
        for (int t = 0; t < count; ++t) acc += value[t] * column[t][i];
        o[i] = acc;
      }
    }
  }
}

void require_product_shapes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& out) {
  if (A.cols() != B.cols() || out.rows() != A.rows() || out.cols() != B.rows())
    throw std::invalid_argument("product_transposed: A is " + shape(A) + ", B " + shape(B) + " and out " +
                                shape(out) + "; expected N x K, M x K and N x M");
}

}  // namespace

void product_transposed(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out) {
  out.setZero(A.rows(), B.rows());
  require_product_shapes(A, B, out);
  accumulate_product_transposed(A, B, 1.0, out);
}

void add_product_transposed(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double alpha,
                            Eigen::MatrixXd& out) {
  require_product_shapes(A, B, out);
  accumulate_product_transposed(A, B, alpha, out);
}

void propagate_covariance(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Qd,
                          const Eigen::MatrixXd& P, Eigen::MatrixXd& work, Eigen::MatrixXd& P_out) {
  work.noalias() = Phi * P;
  P_out = Qd;
  P_out.noalias() += work * Phi.transpose();
}

void symmetrize(Eigen::MatrixXd& M) {
  const Eigen::Index n = M.rows();
  for (Eigen::Index c = 0; c < n; ++c)
    for (Eigen::Index r = c + 1; r < n; ++r) {
      const double v = 0.5 * (M(r, c) + M(c, r));
      M(r, c) = v;
      M(c, r) = v;
    }
}

bool is_symmetric(const Eigen::MatrixXd& M, double rel_tol, double scale) {
  if (M.rows() != M.cols()) return false;
  const SymmetryMeasure measure = measure_symmetry<false>(M);
  if (!measure.finite) return false;
  return measure.max_asymmetry <= rel_tol * std::max(scale, measure.max_abs);
}

void factor_innovation(const Eigen::MatrixXd& S, Eigen::LLT<Eigen::MatrixXd>& llt) {
  require_finite(S, "innovation covariance S", "", "state");
  llt.compute(S);
  if (llt.info() != Eigen::Success) {
    std::ostringstream msg;
    msg << "numerical breakdown: innovation covariance S = H P Hᵀ + R is not positive definite "
           "(smallest eigenvalue "
        << min_eigenvalue(S) << "); check R and the state covariance";
    throw std::runtime_error(msg.str());
  }
}

namespace {

constexpr Eigen::Index kSubstitutionMax = 8;

// K = P_xz S⁻¹ with S = L Lᵀ (L: the lower triangle of `L`, m <= kSubstitutionMax): for each state
// (row of K) one forward and one back substitution, straight from P_xz into K.
void gain_by_substitution(const Eigen::MatrixXd& L, const Eigen::MatrixXd& P_xz, Eigen::MatrixXd& K) {
  const Eigen::Index n = P_xz.rows(), m = P_xz.cols();
  double inverse_diagonal[kSubstitutionMax];
  for (Eigen::Index i = 0; i < m; ++i) inverse_diagonal[i] = 1.0 / L(i, i);
  K.resize(n, m);
  double y[kSubstitutionMax];
  for (Eigen::Index c = 0; c < n; ++c) {
    for (Eigen::Index i = 0; i < m; ++i) {
      double v = P_xz(c, i);
      for (Eigen::Index k = 0; k < i; ++k) v -= L(i, k) * y[k];
      y[i] = v * inverse_diagonal[i];
    }
    for (Eigen::Index i = m - 1; i >= 0; --i) {
      double v = y[i];
      for (Eigen::Index k = i + 1; k < m; ++k) v -= L(k, i) * y[k];
      y[i] = v * inverse_diagonal[i];
    }
    for (Eigen::Index i = 0; i < m; ++i) K(c, i) = y[i];
  }
}

}  // namespace

// S symmetric: Kᵀ = S⁻¹ P_xzᵀ. For the few rows of a typical measurement by substitution; larger
// S through Eigen's blocked triangular solves.
void solve_gain(const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::MatrixXd& P_xz, Eigen::MatrixXd& Kt,
                Eigen::MatrixXd& K) {
  if (P_xz.cols() > kSubstitutionMax) {
    Kt = P_xz.transpose();
    llt.solveInPlace(Kt);
    K = Kt.transpose();
    return;
  }
  gain_by_substitution(llt.matrixLLT(), P_xz, K);
}

void joseph_update(const Eigen::MatrixXd& P, const Eigen::MatrixXd& H, const Eigen::MatrixXd& R,
                   JosephWorkspace& w, UpdateResult& out, Eigen::MatrixXd& P_out) {
  const Eigen::Index n = P.rows(), m = H.rows();
  product_transposed(P, H, w.PHt);  // P Hᵀ over the non-zeros of H
  // S = R + H (P Hᵀ), symmetrized.
  Eigen::MatrixXd& S = out.S;
  S.resize(m, m);
  for (Eigen::Index c = 0; c < m; ++c)
    for (Eigen::Index r = 0; r < m; ++r) {
      double v = 0.0;
      for (Eigen::Index k = 0; k < n; ++k) v += H(r, k) * w.PHt(k, c);
      S(r, c) = R(r, c) + v;
    }
  symmetrize(S);
  factor_innovation(S, w.llt);
  solve_gain(w.llt, w.PHt, w.Kt, out.K);
  const Eigen::MatrixXd& K = out.K;
  // W = (I − K H) P = P − K (P Hᵀ)ᵀ, then W (I − K H)ᵀ + K R Kᵀ = W − (W Hᵀ − K R) Kᵀ. The second
  // step works on W, already small where the update collapsed P: its rounding is relative to W,
  // not to P (a one-step expansion P − K Vᵀ − V Kᵀ loses positivity there; linear_test).
  P_out = P;
  add_product_transposed(K, w.PHt, -1.0, P_out);
  product_transposed(P_out, H, w.WHt);
  add_product_transposed(K, R, -1.0, w.WHt);
  add_product_transposed(w.WHt, K, -1.0, P_out);
}

void apply_gain(const MeasurementModel& joint, const Eigen::VectorXd& predicted, UpdateResult& out,
                const Eigen::VectorXd& x, Eigen::VectorXd& x_out) {
  if (joint.z.size() == 0) return;
  out.innovation = joint.z - predicted;
  x_out = x;
  x_out.noalias() += out.K * out.innovation;
}

}  // namespace pntfuse
