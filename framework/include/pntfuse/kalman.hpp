#pragma once
// Kalman algebra for FusionStrategy implementations (the built-in ekf and ukf use it): linear
// covariance propagation, the innovation factorization and the estimate step of an update.
// Numerical breakdown throws std::runtime_error("numerical breakdown: ...").
#include <pntfuse/export.hpp>
#include <pntfuse/fusion_strategy.hpp>

#include <Eigen/Cholesky>

namespace pntfuse {

// P_out = Φ P Φᵀ + Qd (all N x N); `work` is scratch.
PNTFUSE_SDK_API void propagate_covariance(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Qd,
                                          const Eigen::MatrixXd& P, Eigen::MatrixXd& work,
                                          Eigen::MatrixXd& P_out);

// out = A Bᵀ (A: N x K, B: M x K; out is resized to N x M), column by column with the non-zero
// entries of each row of B: N · nnz(B) multiply-adds, so a sparse H or Φ costs only its
// non-zeros. For the small, thin products of a Kalman update, where a blocked product spends
// more on packing than on arithmetic. `out` must not alias A or B.
PNTFUSE_SDK_API void product_transposed(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out);

// out += α A Bᵀ (shapes as above, out already N x M; must not alias A or B).
PNTFUSE_SDK_API void add_product_transposed(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double alpha,
                                            Eigen::MatrixXd& out);

// M ← (M + Mᵀ)/2 in place.
PNTFUSE_SDK_API void symmetrize(Eigen::MatrixXd& M);

// Square, with |M_rc − M_cr| ≤ rel_tol · max(scale, max|M|) for every pair: symmetric up to the
// rounding of the products that built it (`scale`: the size of their terms, when larger than M).
PNTFUSE_SDK_API bool is_symmetric(const Eigen::MatrixXd& M, double rel_tol = 1e-9, double scale = 0.0);

// Cholesky factor of the innovation covariance S (m x m) into `llt` (reused: a same-size S
// allocates nothing); throws when S has non-finite entries or is not positive definite (naming
// its smallest eigenvalue).
PNTFUSE_SDK_API void factor_innovation(const Eigen::MatrixXd& S, Eigen::LLT<Eigen::MatrixXd>& llt);

// K = P_xz S⁻¹ (N x m) from the factor of S (m x m, symmetric) and P_xz (N x m); Kt (m x N) is
// scratch.
PNTFUSE_SDK_API void solve_gain(const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::MatrixXd& P_xz,
                                Eigen::MatrixXd& Kt, Eigen::MatrixXd& K);

// Scratch of joseph_update, reused across calls (same sizes allocate nothing).
struct JosephWorkspace {
  Eigen::MatrixXd PHt, WHt;         // N x m
  Eigen::LLT<Eigen::MatrixXd> llt;  // Cholesky factor of S
  Eigen::MatrixXd Kt;               // m x N, solve_gain's scratch for m > 8
};

// The covariance step of a Kalman update in Joseph form, valid for any gain:
//   S = H P Hᵀ + R (symmetrized),  K = P Hᵀ S⁻¹,  P_out = (I − K H) P (I − K H)ᵀ + K R Kᵀ,
// evaluated through the rank-m structure of K H: W = P − K (P Hᵀ)ᵀ, P_out = W − (W Hᵀ − K R) Kᵀ
// (4 m N² + O(m² N) multiply-adds, H's zeros skipped); S factored by factor_innovation, K by
// solve_gain. P symmetric N x N, H m x N, R m x m
// symmetric; out.S and out.K are set. Throws like factor_innovation when S is not positive
// definite or not finite.
PNTFUSE_SDK_API void joseph_update(const Eigen::MatrixXd& P, const Eigen::MatrixXd& H, const Eigen::MatrixXd& R,
                                   JosephWorkspace& work, UpdateResult& out, Eigen::MatrixXd& P_out);

// The estimate step of an update with gain out.K (N x m): when the model has a measurement,
// out.innovation = z − predicted (m) and x_out = x + K·innovation; in covariance mode (z empty)
// nothing, since the estimate is then left as it is.
PNTFUSE_SDK_API void apply_gain(const MeasurementModel& joint, const Eigen::VectorXd& predicted,
                                UpdateResult& out, const Eigen::VectorXd& x, Eigen::VectorXd& x_out);

}  // namespace pntfuse
