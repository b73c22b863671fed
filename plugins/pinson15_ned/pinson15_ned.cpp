#include "pinson15_ned.hpp"

#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace pntfuse::inertial {
namespace {

constexpr int kPos = 0, kVel = 3, kTilt = 6, kAccelBias = 9, kGyroBias = 12;

using Vector15d = Eigen::Matrix<double, 15, 1>;

std::string format_vector(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(6);
  s << '[' << v.x() << ", " << v.y() << ", " << v.z() << ']';
  return s.str();
}

// Discretization. F is nearly nilpotent (bias → tilt → velocity → position, 4 links) and its
// only non-nilpotent dynamics are slow (Schuler ω_s ≈ 1.24e-3 rad/s, √(2g/R) ≈ 1.75e-3 1/s,
// Earth and transport rates ≤ 1.2e-4 rad/s, FOGM 1/τ), so for steps of a few seconds the Taylor
// series of Φ and the Van Loan series of Qd (Van Loan 1978, eq. (1.2)-(1.4) term by term)
//   Φ  = Σ_k T_k,  T_0 = I,      T_k = F T_{k−1} Δt/k                      (= (FΔt)^k/k!)
//   Qd = Σ_k M_k,  M_0 = Qc Δt,  M_k = (F M_{k−1} + M_{k−1} Fᵀ) Δt/(k+1)   (= L^k(Qc) Δt^{k+1}/(k+1)!)
// converge in ~10 terms. Each is stopped when its last term is at the rounding level of the sum
// entry by entry: |T_ij| ≤ 1e-16 |Φ_ij|, and for Qd (positive semi-definite, |Qd_ij| ≤
// √(Qd_ii Qd_jj)) M_ij² ≤ (1e-16)² Qd_ii Qd_jj (no square roots; entries with a zero bound stay
// exact zeros). Term counts at Δt = 1 s (references of pinson_discretize_test): Φ stops after
// 8-10 terms and Qd after 8-9 (the total) or 9-11 (each split source, the gyro drive last, its
// position block growing as Δt⁷); against a long-double evaluation the truncation reaches the
// rounding level at 7 (Φ) and 10 (Qd) terms, so the entry-wise stop costs one or two terms, not
// more, and is kept (the tests compare tiny entries relatively).
//
// Evaluation. With F = [[A, B], [0, D]] (A: 9x9 navigation errors, B: 9x6 bias coupling
// [[0,0],[−C,0],[0,C]], D: diagonal FOGM decay) and Qc = diag(Q_nav, q_bias), the bias blocks
// of Φ and Qd are closed forms (e^{DΔt}, q (e^{2dΔt} − 1)/(2d)) and the recursions reduce to
//   Φ:  [T_A T_B]_k = (A [T_A T_B]_{k−1} + [0, B diag(e_{k−1})]) Δt/k,   e_k = (DΔt)^k/k!,
//   Qd: Y = A M11 + M12 Bᵀ,  M11' = (Y + Yᵀ) h,  M12' = (A M12 + B diag(m22) + M12 D) h,
//       m22' = 2 D m22 h,  h = Δt/(k+1).
// A has 44 structural non-zeros of 81 (kPatternCol: the position rows, [f×] and [ω_in×] without
// their diagonals, one entry of ∂ω_en/∂v per tilt row, δE only in its own row), so a product
// A·W is 44 row axpys; the pattern is a compile-time constant (unrolled, no index loads) and F
// is checked against it (anything else falls back to discretize()). The terms are kept as
// 9-row row-major panels of 16 columns ([9 nav | 6 bias | pad], whole SSE2 packets): one A
// pass per term updates the Φ panel and, for the total Qd, the Van Loan panel beside it.
// With split_noise the four sources are not run as four Van Loan series: their Qd come from the
// stored Φ terms (split_qd), Qd_s = Δt Σ_{j,l} G_j G_lᵀ/(j+l+1) with G_j = T_j E_s L_s, so the
// powers of A are computed once for Φ and all sources. Horner's scheme was considered: it needs
// the term count up front and does the same number of A products as the recursion. No heap
// allocation: the results are written into the host's DiscreteDynamics workspace.
// Measured per step at Δt = 1 s (HG9900 level flight; callgrind instructions, and CPU time on a
// shared 2-core AMD EPYC, median of 7 x 5000 calls): total Qd 57 k instructions / 5.6 µs (the
// former per-series 9x9 lazy products: 120 k / 12.3 µs); split_noise 88 k / 7.1 µs (former: one
// series per source, 356 k / 35.9 µs); discretize() (30x30 Van Loan exponential) 59 µs.
// Steps longer than kMaxSeriesStep_s (where the terms grow large before they shrink and rounding
// in the sum starts to matter) or a series that does not converge within kMaxSeriesTerms use the
// exact discretize() instead.
constexpr double kSeriesRelTol = 1e-16;
constexpr double kMaxSeriesStep_s = 10.0;
constexpr int kMaxSeriesTerms = 40;
constexpr int kNav = 9, kBias = 6;
constexpr int kPanel = 16;     // columns per series: 9 navigation, 6 bias, 1 padding (even width)
constexpr int kNavPanel = 10;  // the navigation columns and the padding
constexpr int kNoiseSources = 4;

using Matrix9d = Eigen::Matrix<double, kNav, kNav>;
using Vector6d = Eigen::Matrix<double, kBias, 1>;

// Structural non-zeros of A = F(0:9, 0:9) as built by error_dynamics(), row by row (44 of 81):
// position rows (ρ-scaled latitude/height terms and the identity on velocity; δE enters only
// its own row), velocity rows (δN, δD, the full velocity block, [f×] without its diagonal),
// tilt rows (δN, δD, the single non-zero of ∂ω_en/∂v per row, [ω_in×] without its diagonal).
constexpr int kPatternMax = 7;
constexpr int kRowNnz[kNav] = {3, 4, 1, 7, 7, 7, 5, 5, 5};
constexpr int kRowStart[kNav + 1] = {0, 3, 7, 8, 15, 22, 29, 34, 39, 44};
constexpr int kPatternCol[kNav][kPatternMax] = {
    {0, 2, 3},          {0, 1, 2, 4},       {5},                //
    {0, 2, 3, 4, 5, 7, 8}, {0, 2, 3, 4, 5, 6, 8}, {0, 2, 3, 4, 5, 6, 7},  //
    {0, 2, 4, 7, 8},    {0, 2, 3, 6, 8},    {0, 2, 4, 6, 7}};
constexpr int kPatternNnz = kRowStart[kNav];

// A on its pattern, the two 3x3 blocks of B (velocity rows x accelerometer bias = −C, tilt rows
// x gyro bias = C) and the diagonal d of D (= −1/τ).
struct Partition {
  std::array<double, kPatternNnz> a;
  Eigen::Matrix3d B_accel, B_gyro;
  Vector6d d;
};

// False if F has a non-zero outside that structure (generate_dynamics then uses discretize()).
bool partition(const Matrix15d& F, Partition& p) {
  Matrix9d A = F.topLeftCorner<kNav, kNav>();
  for (int i = 0; i < kNav; ++i)
    for (int t = 0; t < kRowNnz[i]; ++t) {
      double& entry = A(i, kPatternCol[i][t]);
      p.a[kRowStart[i] + t] = entry;
      entry = 0.0;
    }
  Eigen::Matrix<double, kNav, kBias> B = F.topRightCorner<kNav, kBias>();
  p.B_accel = B.block<3, 3>(kVel, 0);
  p.B_gyro = B.block<3, 3>(kTilt, 3);
  B.block<3, 3>(kVel, 0).setZero();
  B.block<3, 3>(kTilt, 3).setZero();
  Eigen::Matrix<double, kBias, kBias> D = F.bottomRightCorner<kBias, kBias>();
  p.d = D.diagonal();
  D.diagonal().setZero();
  return A.isZero(0.0) && B.isZero(0.0) && D.isZero(0.0) &&
         F.bottomLeftCorner<kBias, kNav>().isZero(0.0) && (p.d.array() != 0.0).all();
}

// dst(0:kPanel) = Σ_t a_it W(j_t, col:col+kPanel) for the pattern row I: the pattern is a
// compile-time constant, so the loops unroll into straight 16-wide axpys on registers.
template <int I, int Cols, int Width>
inline void pattern_row(const double* a, const double (&W)[kNav][Width], int col, double* dst) {
  double acc[Cols] = {};
  for (int t = 0; t < kRowNnz[I]; ++t) {
    const double v = a[kRowStart[I] + t];
    const double* w = &W[kPatternCol[I][t]][col];
    for (int c = 0; c < Cols; ++c) acc[c] += v * w[c];
  }
  for (int c = 0; c < Cols; ++c) dst[c] = acc[c];
}

// dst(i, dst_col:dst_col+Cols) = (A · W(:, col:col+Cols))(i, :) for all rows (assigned, so the
// callers need not clear dst first). Kept out of line: inlined into its callers, GCC no longer
// keeps the accumulators in registers.
template <int Cols, int Width, int DstWidth, std::size_t... I>
[[gnu::noinline]] void pattern_multiply(const double* a, const double (&W)[kNav][Width], int col,
                             double (&dst)[kNav][DstWidth], int dst_col, std::index_sequence<I...>) {
  (pattern_row<static_cast<int>(I), Cols>(a, W, col, &dst[I][dst_col]), ...);
}

// Navigation and bias parts of one continuous noise source (Qc = diag(nav, diag(bias))).
struct NoiseBlock {
  Matrix9d nav = Matrix9d::Zero();
  Vector6d bias = Vector6d::Zero();
};

// The terms of the Φ series, kept for the split noise sources (split_qd).
struct PhiTerms {
  int count = 0;                                          // terms 0 .. count−1
  alignas(16) double T[kMaxSeriesTerms + 1][kNav][kPanel];  // [T_A T_B] of term k
  std::array<Vector6d, kMaxSeriesTerms + 1> e;             // (DΔt)^k/k!
};

// The series of Φ and of S Van Loan noise series (see above), in row-major panels of kPanel
// columns: panel 0 holds [T_A T_B], panel s+1 holds [M11 M12] of source s; with `store`, the Φ
// terms are also kept. Each series stops at its own convergence; run() returns false if one did
// not converge.
template <int S>
class SeriesDiscretizer {
 public:
  SeriesDiscretizer(const Partition& F, const std::array<NoiseBlock, S>& noise, double dt_s,
                    PhiTerms* store = nullptr)
      : F_(F), dt_(dt_s), store_(store) {
    double(&T)[kNav][kWidth] = term_[0];
    for (int i = 0; i < kNav; ++i)
      for (int c = 0; c < kWidth; ++c) T[i][c] = 0.0;
    for (int i = 0; i < kNav; ++i) T[i][i] = 1.0;
    e_.setOnes();
    for (int s = 0; s < S; ++s) {
      const int c0 = panel(s);
      for (int i = 0; i < kNav; ++i)
        for (int j = 0; j < kNav; ++j)
          T[i][c0 + j] = 0.5 * (noise[s].nav(i, j) + noise[s].nav(j, i)) * dt_s;
      m22_[s] = noise[s].bias * dt_s;
      bias_axes_[s] = {(noise[s].bias.template head<3>().array() != 0.0).any(),
                       (noise[s].bias.template tail<3>().array() != 0.0).any()};
      has_bias_noise_[s] = bias_axes_[s][0] || bias_axes_[s][1];
      for (int i = 0; i < kBias; ++i) {
        const double two_d = 2.0 * F.d(i);
        bias_variance_[s](i) = noise[s].bias(i) * std::expm1(two_d * dt_s) / two_d;
        bias_bound_[s][i] = std::abs(bias_variance_[s](i));
      }
    }
    std::copy(&T[0][0], &T[0][0] + kNav * kWidth, &sum_[0][0]);
    if (store_) keep_phi_term(T);
  }

  bool run() {
    std::array<bool, S + 1> done{};
    for (int k = 1; k <= kMaxSeriesTerms; ++k) {
      // A converged panel is no longer computed.
      const double(&W)[kNav][kWidth] = term_[cur_];
      double(&N)[kNav][kWidth] = term_[1 - cur_];
      const double h_phi = dt_ / k, h = dt_ / (k + 1);
      if (!done[0]) {
        phi_term(W, N, h_phi);
        if (store_) keep_phi_term(N);
      }
      for (int s = 0; s < S; ++s)
        if (!done[s + 1]) qd_term(W, N, s, h);
      cur_ = 1 - cur_;
      bool all = true;
      if (!done[0]) all = done[0] = phi_converged();
      for (int s = 0; s < S; ++s)
        if (!done[s + 1]) all = (done[s + 1] = qd_converged(s)) && all;
      if (all) return true;
    }
    return false;
  }

  // Results, written into the 15x15 (dynamic) matrices of the DiscreteDynamics.
  void phi(Eigen::MatrixXd& Phi) const {
    Phi.setZero(kStates, kStates);
    for (int j = 0; j < kStates; ++j)
      for (int i = 0; i < kNav; ++i) Phi(i, j) = sum_[i][j];
    Phi.bottomRightCorner<kBias, kBias>().diagonal() = (F_.d * dt_).array().exp().matrix();
  }
  void qd(int s, Eigen::MatrixXd& Qd) const {
    Qd.resize(kStates, kStates);
    const int c0 = panel(s);
    for (int j = 0; j < kNav; ++j)
      for (int i = 0; i < kNav; ++i) Qd(i, j) = sum_[i][c0 + j];  // symmetric by construction
    for (int c = 0; c < kBias; ++c)
      for (int i = 0; i < kNav; ++i) Qd(i, kNav + c) = Qd(kNav + c, i) = sum_[i][c0 + kNav + c];
    Qd.bottomRightCorner<kBias, kBias>() = bias_variance_[s].asDiagonal();
  }

 private:
  static constexpr int kStates = kNav + kBias;
  static constexpr int kWidth = kPanel * (S + 1);
  static constexpr int panel(int source) { return kPanel * (source + 1); }

  void keep_phi_term(const double (&T)[kNav][kWidth]) {
    for (int i = 0; i < kNav; ++i)
      for (int c = 0; c < kPanel; ++c) store_->T[store_->count][i][c] = T[i][c];
    store_->e[store_->count++] = e_;
  }

  // Φ: T' = (A T + [0, B diag(e)]) h, built in place in the next term's panel 0.
  void phi_term(const double (&W)[kNav][kWidth], double (&N)[kNav][kWidth], double h) {
    double a[kPatternNnz];
    for (int e = 0; e < kPatternNnz; ++e) a[e] = F_.a[e] * h;
    pattern_multiply<kPanel>(a, W, 0, N, 0, std::make_index_sequence<kNav>{});
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        N[kVel + r][kNav + c] += h * F_.B_accel(r, c) * e_(c);
        N[kTilt + r][kNav + 3 + c] += h * F_.B_gyro(r, c) * e_(3 + c);
      }
    for (int i = 0; i < kNav; ++i)
      for (int c = 0; c < kPanel; ++c) sum_[i][c] += N[i][c];
    e_ = e_.cwiseProduct(F_.d) * h;
  }

  // Qd source s: Y = (A M11 + M12 Bᵀ) h, M11' = Y + Yᵀ, M12' = (A M12 + B diag(m22) + M12 D) h.
  // A source without bias noise keeps M12 = 0 and needs only the 9 navigation columns.
  void qd_term(const double (&W)[kNav][kWidth], double (&N)[kNav][kWidth], int s, double h) {
    const int c0 = panel(s), c12 = c0 + kNav;
    double a[kPatternNnz];
    for (int e = 0; e < kPatternNnz; ++e) a[e] = F_.a[e] * h;
    double out[kNav][kPanel];
    if (!has_bias_noise_[s]) {
      pattern_multiply<kNavPanel>(a, W, c0, out, 0, std::make_index_sequence<kNav>{});
      for (int i = 0; i < kNav; ++i)
        for (int c = kNavPanel; c < kPanel; ++c) out[i][c] = 0.0;
    } else {
      // A [M11 M12] first, then the B and D terms added to it (each entry the same two-term sum
      // as when they came first: addition commutes).
      pattern_multiply<kPanel>(a, W, c0, out, 0, std::make_index_sequence<kNav>{});
      const bool accel = bias_axes_[s][0], gyro = bias_axes_[s][1];
      for (int i = 0; i < kNav; ++i) {
        const double* m12 = &W[i][c12];
        for (int r = 0; r < 3; ++r) {
          if (accel)
            out[i][kVel + r] += h * (F_.B_accel(r, 0) * m12[0] + F_.B_accel(r, 1) * m12[1] +
                                     F_.B_accel(r, 2) * m12[2]);
          if (gyro)
            out[i][kTilt + r] += h * (F_.B_gyro(r, 0) * m12[3] + F_.B_gyro(r, 1) * m12[4] +
                                      F_.B_gyro(r, 2) * m12[5]);
        }
        double bias_terms[kBias];
        for (int c = 0; c < kBias; ++c) bias_terms[c] = h * F_.d(c) * m12[c];
        for (int c = 0; c < 3; ++c) {
          if (i >= kVel && i < kVel + 3) bias_terms[c] += h * F_.B_accel(i - kVel, c) * m22_[s](c);
          if (i >= kTilt && i < kTilt + 3) bias_terms[3 + c] += h * F_.B_gyro(i - kTilt, c) * m22_[s](3 + c);
        }
        for (int c = 0; c < kBias; ++c) out[i][kNav + c] += bias_terms[c];
      }
      m22_[s] = 2.0 * h * F_.d.cwiseProduct(m22_[s]);
    }
    for (int i = 0; i < kNav; ++i) {
      for (int j = 0; j < kNav; ++j) N[i][c0 + j] = out[i][j] + out[j][i];
      for (int c = kNav; c < kPanel; ++c) N[i][c0 + c] = out[i][c];
      for (int c = 0; c < kPanel; ++c) sum_[i][c0 + c] += N[i][c0 + c];
    }
  }

  bool phi_converged() const {
    const double(&T)[kNav][kWidth] = term_[cur_];
    for (int i = 0; i < kNav; ++i)
      for (int j = 0; j < kStates; ++j)
        if (!(std::abs(T[i][j]) <= kSeriesRelTol * std::abs(sum_[i][j]))) return false;
    return true;
  }

  // M_ij² ≤ tol² Qd_ii Qd_jj (navigation columns) and ≤ tol² Qd_ii q_jj (bias columns, with the
  // closed-form bias variance q).
  bool qd_converged(int s) const {
    const double(&T)[kNav][kWidth] = term_[cur_];
    const int c0 = panel(s);
    double var[kStates];
    for (int i = 0; i < kNav; ++i) var[i] = std::abs(sum_[i][c0 + i]);
    for (int c = 0; c < kBias; ++c) var[kNav + c] = bias_bound_[s][c];
    constexpr double tol2 = kSeriesRelTol * kSeriesRelTol;
    for (int i = 0; i < kNav; ++i) {
      const double row_bound = tol2 * var[i];
      for (int j = 0; j < kStates; ++j) {
        const double m = T[i][c0 + j];
        if (!(m * m <= row_bound * var[j])) return false;
      }
    }
    return true;
  }

  const Partition& F_;
  const double dt_;
  PhiTerms* store_;
  alignas(16) double term_[2][kNav][kWidth];  // current and next term
  alignas(16) double sum_[kNav][kWidth];
  int cur_ = 0;
  Vector6d e_;                             // (DΔt)^k/k! for the Φ coupling
  std::array<Vector6d, S> m22_;            // bias block of the current Qd term
  std::array<Vector6d, S> bias_variance_;  // closed-form bias block of Qd
  std::array<std::array<double, kBias>, S> bias_bound_;
  std::array<bool, S> has_bias_noise_{};
  std::array<std::array<bool, 2>, S> bias_axes_{};  // accelerometer / gyro bias noise present
};

// A noise source as Qc = E L Lᵀ Eᵀ: the three states from `first` driven through the 3x3 factor
// L (diagonal for the bias drives).
struct NoiseFactor {
  int first;
  Eigen::Matrix3d L;
};

// Qd of each noise source from the terms of the Φ series (split_noise): with Φ(uΔt) = Σ_j T_j u^j
// and G_j = T_j E L,
//   Qd = ∫_0^Δt Φ(s) Qc Φ(s)ᵀ ds = Δt Σ_{j,l} G_j G_lᵀ / (j + l + 1),
// exact for the truncated series (no quadrature), so the terms already computed for Φ serve all
// sources; evaluated as Y + Yᵀ with Y = Σ_j G_j Z_jᵀ, Z_j = G_j/(2(2j+1)) + Σ_{l>j} G_l/(j+l+1),
// all sources side by side (G_j: 9 navigation rows, padded to 10 for whole SSE2 packets, x 3
// columns per source). Bias rows: G_j = e_j ∘ L (diagonal), so the navigation x bias block is
// Δt L_cc Σ_j G_j(:, c) Σ_l e_l(c)/(j+l+1), the bias x bias block the closed form.
template <std::size_t S>
void split_qd(const PhiTerms& terms, const std::array<NoiseFactor, S>& factors,
              const std::array<Vector6d, S>& bias_variance, double dt_s,
              std::array<Eigen::MatrixXd*, S> Qd) {
  constexpr int kRows = kNav + 1;  // padded column length
  constexpr int kCols = 3 * static_cast<int>(S);
  static const std::array<double, 2 * kMaxSeriesTerms + 2> inverse = [] {
    std::array<double, 2 * kMaxSeriesTerms + 2> v{};
    for (std::size_t n = 1; n < v.size(); ++n) v[n] = 1.0 / static_cast<double>(n);
    return v;
  }();
  const int K = terms.count;
  // G[j][c][r]: column c (3 per source) of G_j, navigation row r.
  alignas(16) double G[kMaxSeriesTerms + 1][kCols][kRows];
  for (int j = 0; j < K; ++j)
    for (std::size_t s = 0; s < S; ++s) {
      const NoiseFactor& f = factors[s];
      for (int c = 0; c < 3; ++c) {
        double* g = G[j][3 * s + c];
        for (int r = 0; r < kNav; ++r)
          g[r] = terms.T[j][r][f.first] * f.L(0, c) + terms.T[j][r][f.first + 1] * f.L(1, c) +
                 terms.T[j][r][f.first + 2] * f.L(2, c);
        g[kNav] = 0.0;
      }
    }
  alignas(16) double Y[S][kRows][kRows] = {};  // Y[s][i] = column i
  alignas(16) double Z[kCols][kRows];
  for (int j = 0; j < K; ++j) {
    const double w = 0.5 * inverse[2 * j + 1];
    for (int c = 0; c < kCols; ++c)
      for (int r = 0; r < kRows; ++r) Z[c][r] = w * G[j][c][r];
    for (int l = j + 1; l < K; ++l) {
      const double v = inverse[j + l + 1];
      for (int c = 0; c < kCols; ++c)
        for (int r = 0; r < kRows; ++r) Z[c][r] += v * G[l][c][r];
    }
    // Y_s += G_j Z_jᵀ (source s's three columns).
    for (std::size_t s = 0; s < S; ++s)
      for (int c = 3 * static_cast<int>(s); c < 3 * static_cast<int>(s) + 3; ++c)
        for (int i = 0; i < kNav; ++i) {
          const double z = Z[c][i];
          for (int r = 0; r < kRows; ++r) Y[s][i][r] += z * G[j][c][r];
        }
  }
  for (std::size_t s = 0; s < S; ++s) {
    Eigen::MatrixXd& Q = *Qd[s];
    const NoiseFactor& f = factors[s];
    Q.setZero(kNav + kBias, kNav + kBias);
    for (int i = 0; i < kNav; ++i)
      for (int r = 0; r < kNav; ++r) Q(r, i) = dt_s * (Y[s][i][r] + Y[s][r][i]);
    if (f.first < kNav) continue;
    const int b = f.first - kNav;
    for (int c = 0; c < 3; ++c) {
      double cross[kRows] = {};
      for (int j = 0; j < K; ++j) {
        double h = 0.0;
        for (int l = 0; l < K; ++l) h += inverse[j + l + 1] * terms.e[l](b + c);
        for (int r = 0; r < kRows; ++r) cross[r] += h * G[j][3 * s + c][r];
      }
      const double scale = dt_s * f.L(c, c);
      for (int r = 0; r < kNav; ++r) Q(r, f.first + c) = Q(f.first + c, r) = scale * cross[r];
      Q(f.first + c, f.first + c) = bias_variance[s](b + c);
    }
  }
}

Matrix15d block_diagonal(int offset, const Eigen::Matrix3d& block) {
  Matrix15d Q = Matrix15d::Zero();
  Q.block<3, 3>(offset, offset) = block;
  return Q;
}

Eigen::Matrix3d diag_squared(const Eigen::Vector3d& sigma) {
  return sigma.array().square().matrix().asDiagonal();
}

}  // namespace

void Pinson15Ned::configure(const ConfigNode& config) {
  const ConfigNode imu = config.child("imu");
  std::string known;
  for (const std::string& n : imu_preset_names()) known += (known.empty() ? "" : ", ") + n;
  const std::string expected = "expected a known IMU preset (" + known +
                               ") or a map of the six IMU model fields";
  if (imu.is_scalar()) {
    const std::string name = config.string("imu");
    const std::optional<ImuErrorModel> preset = imu_preset(name);
    if (!preset) config.fail("imu", expected + ", got '" + name + "'");
    imu_ = *preset;
  } else if (imu.is_map()) {
    imu_.accel_random_walk_sigma = imu.non_negative_vector("accel_random_walk_sigma", 3);
    imu_.gyro_random_walk_sigma = imu.non_negative_vector("gyro_random_walk_sigma", 3);
    imu_.accel_bias_sigma = imu.non_negative_vector("accel_bias_sigma", 3);
    imu_.accel_bias_tau_s = imu.positive_vector("accel_bias_tau", 3);
    imu_.gyro_bias_sigma = imu.non_negative_vector("gyro_bias_sigma", 3);
    imu_.gyro_bias_tau_s = imu.positive_vector("gyro_bias_tau", 3);
  } else {
    config.fail("imu", expected);
  }

  initial_sigma_.setZero();
  initial_sigma_.segment<3>(kAccelBias) = imu_.accel_bias_sigma;
  initial_sigma_.segment<3>(kGyroBias) = imu_.gyro_bias_sigma;
  if (config.has("initial_sigma")) {
    const ConfigNode s = config.child("initial_sigma");
    if (!s.is_map())
      config.fail("initial_sigma",
                  "expected a map with keys position, velocity, tilt, accel_bias, gyro_bias");
    const std::pair<const char*, int> keys[] = {{"position", kPos},       {"velocity", kVel},
                                                {"tilt", kTilt},          {"accel_bias", kAccelBias},
                                                {"gyro_bias", kGyroBias}};
    for (const auto& [key, offset] : keys)
      if (s.has(key)) initial_sigma_.segment<3>(offset) = s.non_negative_vector(key, 3);
  }

  if (logger().enabled(LogLevel::debug)) {
    logger().debug(label() + ": IMU model accel_random_walk_sigma " +
                   format_vector(imu_.accel_random_walk_sigma) + " m/s/√s, gyro_random_walk_sigma " +
                   format_vector(imu_.gyro_random_walk_sigma) + " rad/√s, accel_bias_sigma " +
                   format_vector(imu_.accel_bias_sigma) + " m/s², accel_bias_tau " +
                   format_vector(imu_.accel_bias_tau_s) + " s, gyro_bias_sigma " +
                   format_vector(imu_.gyro_bias_sigma) + " rad/s, gyro_bias_tau " +
                   format_vector(imu_.gyro_bias_tau_s) + " s");
  }
}

std::vector<std::string> Pinson15Ned::state_names() const {
  return {"pos_n",        "pos_e",        "pos_d",        "vel_n",       "vel_e",
          "vel_d",        "tilt_n",       "tilt_e",       "tilt_d",      "accel_bias_x",
          "accel_bias_y", "accel_bias_z", "gyro_bias_x",  "gyro_bias_y", "gyro_bias_z"};
}

Eigen::MatrixXd Pinson15Ned::initial_covariance() const {
  return initial_sigma_.array().square().matrix().asDiagonal();
}

std::vector<NoiseTerm> Pinson15Ned::initial_covariance_terms() const {
  const std::pair<const char*, int> sources[] = {{"initial_position", kPos},
                                                 {"initial_velocity", kVel},
                                                 {"initial_tilt", kTilt},
                                                 {"initial_accel_bias", kAccelBias},
                                                 {"initial_gyro_bias", kGyroBias}};
  std::vector<NoiseTerm> terms;
  for (const auto& [name, offset] : sources)
    terms.push_back(NoiseTerm{
        name, block_diagonal(offset, diag_squared(initial_sigma_.segment<3>(offset)))});
  return terms;
}

// Linearized error dynamics δẋ = F δx, all partial derivatives exact to first order.
// Notation: L latitude, h height, ρ_N = R_N + h, ρ_E = R_E + h, R_N' = dR_N/dL, R_E' = dR_E/dL,
// Ω Earth rate, ω_in = ω_ie + ω_en, f = f^n, C = C_b^n; δL = δN/ρ_N, δh = −δD.
//
// Position (T&W (12.14)-(12.16) differentiated with the metre scaling at the true position; the
// R_N' terms cancel in the north row):
//   δṄ = δv_N + (v_N δD − v_D δN)/ρ_N
//   δĖ = δv_E + v_E (tan L/ρ_N − R_E'/(ρ_E ρ_N)) δN + (v_N R_E'/(ρ_E ρ_N) − v_D/ρ_E − v_N tan L/ρ_N) δE
//        + v_E δD/ρ_E
//   δḊ = δv_D
// Velocity (T&W (12.11), Groves (14.67) with δψ_Groves = −ψ):
//   δv̇ = [f×] ψ − C δb_a + [v×](2 δω_ie + δω_en) − [(2ω_ie + ω_en)×] δv + δg
// Attitude (T&W (12.6), Groves (14.64)):
//   ψ̇ = −[ω_in×] ψ + δω_in + C δb_g
// where δω_ie = ∂ω_ie/∂L δL, δω_en = ∂ω_en/∂L δL + ∂ω_en/∂h δh + ∂ω_en/∂v δv, and
// δg = ∂g/∂L δL + ∂g/∂h δh (earth::gravity_ned_partials). The vertical channel: ∂g_D/∂h ≈ −2g/R,
// so δv̇_D ∋ (−2g/R)(−δD) = +2g/R δD: unstable with time constant √(R/2g) ≈ 570 s.
// Biases: δḃ = −δb/τ per axis (FOGM).
//
// The thesis' printed matrices (§2.4.4, eqs (30)-(37)) must not be used as printed: its "F_vp"
// row 1 has v_e(2Ω cos L · v_e/(R cos²L)) where T&W (12.11) give −v_e(2Ω cos L + v_e/(R cos²L));
// its F_εε (1,2) has −Ω sin L + v_e/(R tan L) instead of −(Ω sin L + v_e tan L/R); it omits the
// −2g/R height term of gravity (the vertical channel) in F_vp (3,3); and F_aa, F_gg are printed
// with +1/τ instead of −1/τ.
Matrix15d Pinson15Ned::error_dynamics(const NavSolution& ref) const {
  const double L = ref.lat_rad, h = ref.alt_m;
  const double sL = std::sin(L), cL = std::cos(L), tL = std::tan(L);
  const double RN = earth::meridian_radius_m(L), RE = earth::transverse_radius_m(L);
  const double rhoN = RN + h, rhoE = RE + h;
  const double D = 1.0 - earth::kEccentricitySq * sL * sL;
  const double dRN = 3.0 * earth::kEccentricitySq * sL * cL * RN / D;  // from Groves (2.105)
  const double dRE = earth::kEccentricitySq * sL * cL * RE / D;        // from Groves (2.106)
  const Eigen::Vector3d& v = ref.v_ned;
  const double vN = v.x(), vE = v.y(), vD = v.z();
  const double W = earth::kOmegaIe_rad_s;
  const Eigen::Vector3d w_ie = earth::omega_ie_n(L);
  const Eigen::Vector3d w_en = earth::omega_en_n(L, h, v);

  const Eigen::Vector3d dwie_dL(-W * sL, 0.0, -W * cL);
  const Eigen::Vector3d dwen_dL(-vE * dRE / (rhoE * rhoE), vN * dRN / (rhoN * rhoN),
                                -vE * (1.0 / (cL * cL * rhoE) - tL * dRE / (rhoE * rhoE)));
  const Eigen::Vector3d dwen_dh(-vE / (rhoE * rhoE), vN / (rhoN * rhoN), vE * tL / (rhoE * rhoE));
  Eigen::Matrix3d dwen_dv;
  dwen_dv << 0.0, 1.0 / rhoE, 0.0,  //
      -1.0 / rhoN, 0.0, 0.0,        //
      0.0, -tL / rhoE, 0.0;
  const earth::GravityPartials dg = earth::gravity_ned_partials(L, h);
  const Eigen::Matrix3d V = skew(v);
  const Eigen::Matrix3d& C = ref.C_b_n;

  Matrix15d F = Matrix15d::Zero();
  // Position rows.
  F(0, 0) = -vD / rhoN;
  F(0, 2) = vN / rhoN;
  F(1, 0) = vE * (tL / rhoN - dRE / (rhoE * rhoN));
  F(1, 1) = vN * dRE / (rhoE * rhoN) - vD / rhoE - vN * tL / rhoN;
  F(1, 2) = vE / rhoE;
  F.block<3, 3>(kPos, kVel).setIdentity();
  // Velocity rows: columns δN (via δL) and δD (via δh = −δD); δE does not enter.
  F.block<3, 1>(kVel, 0) = (dg.d_dlat + V * (2.0 * dwie_dL + dwen_dL)) / rhoN;
  F.block<3, 1>(kVel, 2) = -(dg.d_dalt + V * dwen_dh);
  F.block<3, 3>(kVel, kVel) = V * dwen_dv - skew(2.0 * w_ie + w_en);
  F.block<3, 3>(kVel, kTilt) = skew(ref.f_ned);
  F.block<3, 3>(kVel, kAccelBias) = -C;
  // Tilt rows.
  F.block<3, 1>(kTilt, 0) = (dwie_dL + dwen_dL) / rhoN;
  F.block<3, 1>(kTilt, 2) = -dwen_dh;
  F.block<3, 3>(kTilt, kVel) = dwen_dv;
  F.block<3, 3>(kTilt, kTilt) = -skew(w_ie + w_en);
  F.block<3, 3>(kTilt, kGyroBias) = C;
  // Bias rows.
  F.block<3, 3>(kAccelBias, kAccelBias) = (-imu_.accel_bias_tau_s.cwiseInverse()).asDiagonal();
  F.block<3, 3>(kGyroBias, kGyroBias) = (-imu_.gyro_bias_tau_s.cwiseInverse()).asDiagonal();
  return F;
}

namespace {

// Spectral densities of the four continuous noise sources: white accelerometer / gyro noise
// through C_b^n into velocity and tilt, FOGM drive 2σ²/τ per bias axis.
struct NoiseDensities {
  Eigen::Matrix3d velocity, tilt;
  Vector6d bias_drive;
};

NoiseDensities noise_densities(const ImuErrorModel& imu, const Eigen::Matrix3d& C) {
  NoiseDensities q;
  q.velocity = C * diag_squared(imu.accel_random_walk_sigma) * C.transpose();
  q.tilt = C * diag_squared(imu.gyro_random_walk_sigma) * C.transpose();
  q.bias_drive.head<3>() = 2.0 * imu.accel_bias_sigma.array().square() / imu.accel_bias_tau_s.array();
  q.bias_drive.tail<3>() = 2.0 * imu.gyro_bias_sigma.array().square() / imu.gyro_bias_tau_s.array();
  return q;
}

// The four sources of noise_terms(), as navigation / bias blocks.
std::array<NoiseBlock, kNoiseSources> noise_blocks(const ImuErrorModel& imu, const Eigen::Matrix3d& C) {
  const NoiseDensities d = noise_densities(imu, C);
  std::array<NoiseBlock, kNoiseSources> q;
  q[0].nav.block<3, 3>(kVel, kVel) = d.velocity;
  q[1].nav.block<3, 3>(kTilt, kTilt) = d.tilt;
  q[2].bias.head<3>() = d.bias_drive.head<3>();
  q[3].bias.tail<3>() = d.bias_drive.tail<3>();
  return q;
}

// Their sum (the sources occupy disjoint blocks).
NoiseBlock total_noise_block(const ImuErrorModel& imu, const Eigen::Matrix3d& C) {
  const NoiseDensities d = noise_densities(imu, C);
  NoiseBlock total;
  total.nav.block<3, 3>(kVel, kVel) = d.velocity;
  total.nav.block<3, 3>(kTilt, kTilt) = d.tilt;
  total.bias = d.bias_drive;
  return total;
}

// The same sources as factors (split_qd): Qc_s = E L Lᵀ Eᵀ.
std::array<NoiseFactor, kNoiseSources> noise_factors(const ImuErrorModel& imu, const Eigen::Matrix3d& C) {
  const Eigen::Vector3d accel_drive =
      (2.0 * imu.accel_bias_sigma.array().square() / imu.accel_bias_tau_s.array()).sqrt();
  const Eigen::Vector3d gyro_drive =
      (2.0 * imu.gyro_bias_sigma.array().square() / imu.gyro_bias_tau_s.array()).sqrt();
  return {{{kVel, C * imu.accel_random_walk_sigma.asDiagonal()},
           {kTilt, C * imu.gyro_random_walk_sigma.asDiagonal()},
           {kAccelBias, accel_drive.asDiagonal()},
           {kGyroBias, gyro_drive.asDiagonal()}}};
}

const std::array<const char*, kNoiseSources> kNoiseNames{
    "velocity_random_walk", "angle_random_walk", "accel_bias_drive", "gyro_bias_drive"};

}  // namespace

std::vector<NoiseTerm> Pinson15Ned::noise_terms(const Eigen::Matrix3d& C_b_n) const {
  const std::array<NoiseBlock, kNoiseSources> q = noise_blocks(imu_, C_b_n);
  std::vector<NoiseTerm> terms;
  for (int s = 0; s < kNoiseSources; ++s) {
    Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(kStates, kStates);
    Q.topLeftCorner<kNav, kNav>() = q[s].nav;
    Q.bottomRightCorner<kBias, kBias>().diagonal() = q[s].bias;
    terms.push_back(NoiseTerm{kNoiseNames[s], std::move(Q)});
  }
  return terms;
}

std::optional<ContinuousModel> Pinson15Ned::continuous_model(const NavSolution& reference) const {
  return ContinuousModel{error_dynamics(reference), noise_terms(reference.C_b_n)};
}

void Pinson15Ned::generate_dynamics(const NavSolution& reference, double t_from_s, double t_to_s,
                                    bool split_noise, DiscreteDynamics& out) const {
  const double dt_s = t_to_s - t_from_s;
  if (!(dt_s >= 0.0))
    throw std::invalid_argument(label() + ": generate_dynamics needs t_to >= t_from");
  const Matrix15d F = error_dynamics(reference);
  Partition sparse;
  if (dt_s <= kMaxSeriesStep_s && partition(F, sparse)) {
    if (split_noise) {
      PhiTerms terms;
      SeriesDiscretizer<0> series(sparse, {}, dt_s, &terms);
      if (series.run()) {
        series.phi(out.Phi);
        const std::array<NoiseFactor, kNoiseSources> factors = noise_factors(imu_, reference.C_b_n);
        std::array<Vector6d, kNoiseSources> bias_variance;
        std::array<Eigen::MatrixXd*, kNoiseSources> Qd;
        out.Qd_terms.resize(kNoiseSources);
        for (int s = 0; s < kNoiseSources; ++s) {
          bias_variance[s].setZero();
          if (factors[s].first >= kNav)
            for (int c = 0; c < 3; ++c) {
              const int b = factors[s].first - kNav + c;
              const double two_d = 2.0 * sparse.d(b);
              bias_variance[s](b) =
                  factors[s].L(c, c) * factors[s].L(c, c) * std::expm1(two_d * dt_s) / two_d;
            }
          out.Qd_terms[s].source = kNoiseNames[s];
          Qd[s] = &out.Qd_terms[s].Q;
        }
        split_qd(terms, factors, bias_variance, dt_s, Qd);
        out.Qd = out.Qd_terms[0].Q;
        for (int s = 1; s < kNoiseSources; ++s) out.Qd += out.Qd_terms[s].Q;
        return;
      }
    } else {
      SeriesDiscretizer<1> series(sparse, {total_noise_block(imu_, reference.C_b_n)}, dt_s);
      if (series.run()) {
        series.phi(out.Phi);
        series.qd(0, out.Qd);
        return;
      }
    }
  }
  discretize(ContinuousModel{F, noise_terms(reference.C_b_n)}, dt_s, split_noise, out);
}

Eigen::VectorXd Pinson15Ned::error_state(const InertialState& indicated,
                                         const InertialState& truth) const {
  const NavSolution& i = indicated.nav;
  const NavSolution& t = truth.nav;
  Vector15d x;
  x.segment<3>(kPos) =
      earth::ned_offset_m(t.lat_rad, t.lon_rad, t.alt_m, i.lat_rad, i.lon_rad, i.alt_m);
  x.segment<3>(kVel) = i.v_ned - t.v_ned;
  // C_ind C_trueᵀ = exp(−[ψ×]) ≈ I − [ψ×].
  x.segment<3>(kTilt) = -log_so3(i.C_b_n * t.C_b_n.transpose());
  x.segment<3>(kAccelBias) = indicated.accel_bias - truth.accel_bias;
  x.segment<3>(kGyroBias) = indicated.gyro_bias - truth.gyro_bias;
  return x;
}

void Pinson15Ned::correct(InertialState& indicated, const Eigen::VectorXd& x) const {
  if (x.size() != kStates)
    throw std::invalid_argument(label() + ": correct() needs 15 states, got " +
                                std::to_string(x.size()));
  NavSolution& nav = indicated.nav;
  const double rhoN = earth::meridian_radius_m(nav.lat_rad) + nav.alt_m;
  const double rhoE = earth::transverse_radius_m(nav.lat_rad) + nav.alt_m;
  nav.lon_rad = std::remainder(nav.lon_rad - x(1) / (rhoE * std::cos(nav.lat_rad)), 2.0 * M_PI);
  nav.lat_rad -= x(0) / rhoN;
  nav.alt_m += x(2);
  nav.v_ned -= x.segment<3>(kVel);
  nav.C_b_n = orthonormalize(exp_so3(x.segment<3>(kTilt)) * nav.C_b_n);
  indicated.accel_bias -= x.segment<3>(kAccelBias);
  indicated.gyro_bias -= x.segment<3>(kGyroBias);
}

}  // namespace pntfuse::inertial
