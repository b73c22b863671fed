// The Kalman algebra of kalman.hpp against plain Eigen expressions: the sparse column sweeps
// (product_transposed, add_product_transposed), propagate_covariance, the gain by substitution
// against Eigen's LLT solve on both sides of its size switch, joseph_update against the textbook Joseph form and on an indefinite S, and is_symmetric on
// non-finite input.
#include <pntfuse/kalman.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

// Random N x M with about `zero_fraction` exact zeros.
Eigen::MatrixXd random_sparse(Eigen::Index rows, Eigen::Index cols, double zero_fraction, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = u(rng) < zero_fraction ? 0.0 : g(rng);
  return M;
}

double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

TEST(KalmanAlgebra, ProductTransposedEqualsEigenForAllShapesAndSparsities) {
  std::mt19937_64 rng(11);
  // Row counts around the 16-row chunks, depths around the 64-entry gather segments.
  for (Eigen::Index n : {1, 2, 3, 15, 16, 17, 31, 33, 70})
    for (Eigen::Index depth : {1, 3, 16, 63, 64, 65, 130})
      for (Eigen::Index m : {1, 3, 16})
        for (double zeros : {0.0, 0.5, 0.95}) {
          const Eigen::MatrixXd A = random_sparse(n, depth, 0.0, rng), B = random_sparse(m, depth, zeros, rng);
          Eigen::MatrixXd out(5, 5);  // wrong size: product_transposed resizes
          pntfuse::product_transposed(A, B, out);
          const Eigen::MatrixXd expected = A * B.transpose();
          ASSERT_EQ(out.rows(), n);
          ASSERT_EQ(out.cols(), m);
          EXPECT_LT(relative_error(out, expected), 1e-13) << n << " " << depth << " " << m << " " << zeros;
          Eigen::MatrixXd acc = random_sparse(n, m, 0.0, rng);
          const Eigen::MatrixXd acc_expected = acc - 0.5 * expected;
          pntfuse::add_product_transposed(A, B, -0.5, acc);
          EXPECT_LT(relative_error(acc, acc_expected), 1e-13) << n << " " << depth << " " << m;
        }
}

TEST(KalmanAlgebra, ProductTransposedRejectsWrongShapesAndKeepsNaN) {
  Eigen::MatrixXd out(3, 3);
  EXPECT_THROW(pntfuse::add_product_transposed(Eigen::MatrixXd::Ones(3, 4), Eigen::MatrixXd::Ones(3, 5), 1.0, out),
               std::invalid_argument);
  EXPECT_THROW(pntfuse::add_product_transposed(Eigen::MatrixXd::Ones(3, 4), Eigen::MatrixXd::Ones(2, 4), 1.0, out),
               std::invalid_argument);
  // A NaN in B is not taken for a zero: it reaches the product, as in the dense product.
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(2, 4);
  B(1, 2) = std::numeric_limits<double>::quiet_NaN();
  pntfuse::product_transposed(Eigen::MatrixXd::Ones(3, 4), B, out);
  EXPECT_TRUE(out.col(0).isZero(0.0));
  EXPECT_TRUE(out.col(1).array().isNaN().all());
}

TEST(KalmanAlgebra, PropagateCovarianceEqualsTheProductForSparseAndNonSymmetricInput) {
  std::mt19937_64 rng(3);
  for (Eigen::Index n : {1, 9, 16, 42, 63, 64, 80}) {
    Eigen::MatrixXd Phi = random_sparse(n, n, 0.6, rng);
    Phi.diagonal().array() += 1.0;
    const Eigen::MatrixXd L = random_sparse(n, n, 0.0, rng);
    const Eigen::MatrixXd P = L * L.transpose(), Qd = 1e-3 * P;
    Eigen::MatrixXd work, P_out;
    pntfuse::propagate_covariance(Phi, Qd, P, work, P_out);
    EXPECT_LT(relative_error(P_out, Phi * P * Phi.transpose() + Qd), 1e-13) << n;
    // Not symmetric P: still Φ P Φᵀ + Qd.
    const Eigen::MatrixXd A = random_sparse(n, n, 0.0, rng);
    pntfuse::propagate_covariance(Phi, Qd, A, work, P_out);
    EXPECT_LT(relative_error(P_out, Phi * A * Phi.transpose() + Qd), 1e-13) << n;
  }
}

TEST(KalmanAlgebra, GainBySubstitutionEqualsTheCholeskySolve) {
  std::mt19937_64 rng(5);
  for (Eigen::Index m : {1, 2, 3, 8, 9, 12}) {
    const Eigen::MatrixXd L = random_sparse(m, m, 0.0, rng);
    const Eigen::MatrixXd S = L * L.transpose() + Eigen::MatrixXd::Identity(m, m);
    const Eigen::MatrixXd P_xz = random_sparse(16, m, 0.3, rng);
    Eigen::LLT<Eigen::MatrixXd> llt;
    pntfuse::factor_innovation(S, llt);
    Eigen::MatrixXd Kt, K;
    pntfuse::solve_gain(llt, P_xz, Kt, K);
    ASSERT_EQ(K.rows(), 16);
    ASSERT_EQ(K.cols(), m);
    EXPECT_LT(relative_error(K * S, P_xz), 1e-12) << m;
    EXPECT_LT(relative_error(K, P_xz * S.inverse()), 1e-12) << m;
  }
}

TEST(KalmanAlgebra, JosephUpdateEqualsTheTextbookJosephForm) {
  std::mt19937_64 rng(7);
  // m on both sides of the written-out substitution (<= 8 rows), sparse and dense H.
  for (Eigen::Index m : {1, 2, 3, 8, 9})
    for (double zeros : {0.0, 0.7}) {
      const Eigen::Index n = 16;
      const Eigen::MatrixXd L = random_sparse(n, n, 0.0, rng);
      const Eigen::MatrixXd P = L * L.transpose();
      Eigen::MatrixXd H = random_sparse(m, n, zeros, rng);
      H.col(0).setOnes();  // no all-zero row
      const Eigen::MatrixXd LR = random_sparse(m, m, 0.0, rng);
      const Eigen::MatrixXd R = LR * LR.transpose() + Eigen::MatrixXd::Identity(m, m);
      pntfuse::JosephWorkspace work;
      pntfuse::UpdateResult out;
      Eigen::MatrixXd P_out;
      pntfuse::joseph_update(P, H, R, work, out, P_out);
      const Eigen::MatrixXd S = H * P * H.transpose() + R;
      const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
      const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) - K * H;
      EXPECT_LT(relative_error(out.S, S), 1e-13) << m;
      EXPECT_LT(relative_error(out.K, K), 1e-10) << m;
      EXPECT_LT(relative_error(P_out, A * P * A.transpose() + K * R * K.transpose()), 1e-10) << m;
    }
}

TEST(KalmanAlgebra, JosephUpdateRejectsAnIndefiniteInnovationCovariance) {
  for (Eigen::Index m : {1, 3, 9}) {
    const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(4, 4);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, 4);
    for (Eigen::Index r = 0; r < m; ++r) H(r, r % 4) = 1.0;
    const Eigen::MatrixXd R = -2.0 * Eigen::MatrixXd::Identity(m, m);  // S = H Hᵀ − 2 I: indefinite
    pntfuse::JosephWorkspace work;
    pntfuse::UpdateResult out;
    Eigen::MatrixXd P_out;
    try {
      pntfuse::joseph_update(P, H, R, work, out, P_out);
      ADD_FAILURE() << "no error for m = " << m;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("numerical breakdown: innovation covariance S"), std::string::npos)
          << e.what();
    }
  }
}

TEST(KalmanAlgebra, IsSymmetricIsFalseForNonFiniteAndAsymmetricMatrices) {
  for (Eigen::Index n : {1, 2, 5, 16}) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n);
    EXPECT_TRUE(pntfuse::is_symmetric(M)) << n;
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
      for (Eigen::Index i = 0; i < M.size(); ++i) {
        Eigen::MatrixXd B = M;
        B.data()[i] = bad;
        EXPECT_FALSE(pntfuse::is_symmetric(B)) << n << " entry " << i;
      }
    if (n > 1) {
      M(n - 1, 0) = 1e-6;
      EXPECT_FALSE(pntfuse::is_symmetric(M)) << n;
      EXPECT_TRUE(pntfuse::is_symmetric(M, 1e-5)) << n;
    }
  }
}

}  // namespace
