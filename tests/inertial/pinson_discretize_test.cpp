// Discretization of the Pinson-15 model: the block's fixed-size series (generate_dynamics)
// against RK4 integration of Φ̇ = FΦ, Ṗ = FP + PFᵀ + Qc and against the generic exact
// discretized() (30x30 Van Loan matrix exponential), at a dynamic reference.
#include <pntfuse/value_calls.hpp>
#include "test_util.hpp"

#include <pntfuse/discretize.hpp>
#include <pntfuse/earth.hpp>
#include <pntfuse/rotation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <ctime>
#include <cstdio>
#include <limits>

namespace pntfuse::inertial {
namespace {

NavSolution dynamic_reference() {
  NavSolution ref;
  ref.lat_rad = 0.72;
  ref.lon_rad = -1.3;
  ref.alt_m = 3000.0;
  ref.v_ned = Eigen::Vector3d(210.0, -95.0, 6.0);
  ref.C_b_n = dcm_from_euler(0.35, -0.1, 2.4);
  ref.f_ned = Eigen::Vector3d(1.5, -3.0, -10.4);  // accelerating, banked turn
  ref.omega_ib_b = Eigen::Vector3d(0.01, -0.02, 0.08);
  return ref;
}

// Entry-wise error of A against B, scaled so that entries of very different physical size are
// compared fairly: |A_ij − B_ij| / (|B_ij| + 1e-9 max|B|) for Φ; for a covariance, relative to
// √(B_ii B_jj) (the size a correlation of 1 would have).
double phi_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const double floor = 1e-9 * B.cwiseAbs().maxCoeff();
  return ((A - B).cwiseAbs().array() / (B.cwiseAbs().array() + floor)).maxCoeff();
}

double cov_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < B.rows(); ++i)
    for (Eigen::Index j = 0; j < B.cols(); ++j) {
      const double scale = std::sqrt(B(i, i) * B(j, j));
      if (scale > 0.0) worst = std::max(worst, std::abs(A(i, j) - B(i, j)) / scale);
    }
  return worst;
}

// Norm-wise relative difference, the accuracy a general matrix exponential (scaling and squaring
// with Padé) guarantees: |A − B|_max / |B|_max.
double normwise_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).cwiseAbs().maxCoeff() / B.cwiseAbs().maxCoeff();
}

struct Rk4Result {
  Eigen::MatrixXd Phi, Qd;
};

// RK4 with fixed steps of Φ̇ = FΦ and Ṗ = FP + PFᵀ + Qc from Φ = I, P = 0 (P stays symmetric,
// so PFᵀ = (FP)ᵀ).
Rk4Result rk4(const ContinuousModel& model, double dt_s, double step_s) {
  Matrix15d Qc = Matrix15d::Zero();
  for (const NoiseTerm& term : model.noise) Qc += term.Q;
  const Matrix15d F = model.F;
  auto dP = [&](const Matrix15d& P) -> Matrix15d {
    const Matrix15d FP = F * P;
    return FP + FP.transpose() + Qc;
  };
  Matrix15d Phi = Matrix15d::Identity(), P = Matrix15d::Zero();
  const int steps = static_cast<int>(std::lround(dt_s / step_s));
  for (int k = 0; k < steps; ++k) {
    const Matrix15d k1 = F * Phi, k2 = F * (Phi + 0.5 * step_s * k1),
                    k3 = F * (Phi + 0.5 * step_s * k2), k4 = F * (Phi + step_s * k3);
    Phi += step_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const Matrix15d m1 = dP(P), m2 = dP(P + 0.5 * step_s * m1), m3 = dP(P + 0.5 * step_s * m2),
                    m4 = dP(P + step_s * m3);
    P += step_s / 6.0 * (m1 + 2.0 * m2 + 2.0 * m3 + m4);
  }
  return {Phi, P};
}

TEST(Pinson15Discretize, SeriesMatchesFineRk4AtOneSecond) {
  const auto block = test::make_pinson("imu: hg1700\n");
  const NavSolution ref = dynamic_reference();
  const DiscreteDynamics d = dynamics_of(*block, ref, 100.0, 101.0, true);
  const ContinuousModel model = *block->continuous_model(ref);
  const Rk4Result r = rk4(model, 1.0, 1e-3);
  const double e_phi = phi_error(d.Phi, r.Phi), e_qd = cov_error(d.Qd, r.Qd);
  std::printf("[discretize] Δt = 1 s vs RK4 (1e-3 s steps): Φ max scaled entry error %.3g, "
              "Qd %.3g\n", e_phi, e_qd);
  EXPECT_LT(e_phi, 1e-13);
  EXPECT_LT(e_qd, 1e-12);
  // One noise source on its own (the error budget's split; all sources are compared with the
  // exponential below): the gyro drive, whose position covariance grows as t⁷, is the hardest.
  // Its difference is RK4's own h⁴ truncation: measured 2.1e-11 at 1e-3 s steps, 1.3e-12 at
  // 5e-4 s, 8.4e-14 at 2.5e-4 s.
  ASSERT_EQ(d.Qd_terms.size(), model.noise.size());
  ASSERT_EQ(d.Qd_terms[3].source, "gyro_bias_drive");
  const Rk4Result rg = rk4(ContinuousModel{model.F, {model.noise[3]}}, 1.0, 1e-3);
  const double e_gyro = cov_error(d.Qd_terms[3].Q, rg.Qd);
  std::printf("[discretize]   Qd term gyro_bias_drive vs RK4: %.3g\n", e_gyro);
  EXPECT_LT(e_gyro, 5e-11);
}

TEST(Pinson15Discretize, SeriesMatchesExactVanLoanExponential) {
  const auto block = test::make_pinson("imu: hg1700\n");
  const NavSolution ref = dynamic_reference();
  const ContinuousModel model = *block->continuous_model(ref);
  for (double dt : {0.0, 0.01, 0.1, 1.0, 2.0, 5.0, 10.0}) {
    const DiscreteDynamics d = dynamics_of(*block, ref, 0.0, dt, true);
    const DiscreteDynamics exact = discretized(model, dt, true);
    const double e_phi = normwise_error(d.Phi, exact.Phi);
    const double e_qd = dt > 0.0 ? normwise_error(d.Qd, exact.Qd) : d.Qd.cwiseAbs().maxCoeff();
    std::printf("[discretize] Δt = %5.2f s vs Van Loan expm (norm-wise): Φ %.3g, Qd %.3g\n", dt,
                e_phi, e_qd);
    EXPECT_LT(e_phi, 1e-13) << dt;
    EXPECT_LT(e_qd, 1e-13) << dt;
    ASSERT_EQ(d.Qd_terms.size(), exact.Qd_terms.size());
    double worst_term = 0.0;
    for (std::size_t i = 0; i < d.Qd_terms.size() && dt > 0.0; ++i) {
      EXPECT_EQ(d.Qd_terms[i].source, exact.Qd_terms[i].source);
      const double e = normwise_error(d.Qd_terms[i].Q, exact.Qd_terms[i].Q);
      worst_term = std::max(worst_term, e);
      EXPECT_LT(e, 3e-13) << d.Qd_terms[i].source;  // the exponential's own error (1.2e-13 at 10 s)
    }
    if (dt > 0.0) std::printf("[discretize]   worst split Qd term: %.3g\n", worst_term);
  }
}

// Φ and Qd by the same series in extended precision (long double, 80 terms, no stop): the error
// of generate_dynamics itself, where RK4 and the double-precision exponential above are limited
// by their own (1e-15 .. 1e-13). Entry-wise for Φ, per source relative to √(Q_ii Q_jj) for Qd,
// at a dynamic and a near-polar slow reference, three IMU models (one with short bias τ), steps
// up to the series' limit. Measured ≤ 1.1e-15 (Φ) and ≤ 9.3e-16 (Qd).
TEST(Pinson15Discretize, SeriesMatchExtendedPrecisionToRounding) {
  if (std::numeric_limits<long double>::digits <= std::numeric_limits<double>::digits)
    GTEST_SKIP() << "long double is not wider than double on this platform";
  using MatrixL = Eigen::Matrix<long double, 15, 15>;
  auto series = [](const MatrixL& F, const MatrixL& Qc, long double dt, MatrixL& Phi, MatrixL& Qd) {
    MatrixL T = MatrixL::Identity(), M = Qc * dt;
    Phi = T;
    Qd = M;
    for (int k = 1; k <= 80; ++k) {
      T = (F * T).eval() * (dt / k);
      Phi += T;
      const MatrixL FM = F * M;
      M = (FM + FM.transpose()) * (dt / (k + 1));
      Qd += M;
    }
  };
  NavSolution slow = dynamic_reference();
  slow.lat_rad = 1.3;
  slow.v_ned = Eigen::Vector3d(0.5, 0.2, 0.0);
  slow.f_ned = Eigen::Vector3d(0.0, 0.0, -9.8);
  double worst_phi = 0.0, worst_qd = 0.0;
  for (const char* imu : {"imu: hg1700\n", "imu: hg9900\n",
                          "imu: {accel_random_walk_sigma: 1e-3, gyro_random_walk_sigma: 1e-5, "
                          "accel_bias_sigma: 1e-3, accel_bias_tau: 60, gyro_bias_sigma: 1e-5, "
                          "gyro_bias_tau: 30}\n"}) {
    const auto block = test::make_pinson(imu);
    for (const NavSolution& ref : {dynamic_reference(), slow}) {
      const ContinuousModel model = *block->continuous_model(ref);
      for (double dt : {0.1, 1.0, 5.0, 10.0}) {
        const DiscreteDynamics d = dynamics_of(*block, ref, 0.0, dt, true);
        const DiscreteDynamics total = dynamics_of(*block, ref, 0.0, dt, false);
        MatrixL Phi, Qd, Qd_total = MatrixL::Zero();
        for (std::size_t s = 0; s < model.noise.size(); ++s) {
          series(model.F.cast<long double>(), model.noise[s].Q.cast<long double>(), dt, Phi, Qd);
          Qd_total += Qd;
          const double e = cov_error(d.Qd_terms[s].Q, Qd.cast<double>());
          worst_qd = std::max(worst_qd, e);
          EXPECT_LT(e, 1e-14) << imu << " dt " << dt << " " << d.Qd_terms[s].source;
        }
        const double e_phi = phi_error(d.Phi, Phi.cast<double>());
        const double e_total = cov_error(total.Qd, Qd_total.cast<double>());
        worst_phi = std::max(worst_phi, e_phi);
        worst_qd = std::max(worst_qd, e_total);
        EXPECT_LT(e_phi, 1e-14) << imu << " dt " << dt;
        EXPECT_LT(e_total, 1e-14) << imu << " dt " << dt;
        // The series, not the fallback, produced these (the exponential differs in the last bits).
        EXPECT_NE(d.Phi, discretized(model, dt, false).Phi) << dt;
      }
    }
  }
  std::printf("[discretize] vs extended precision: Φ %.3g entry-wise, Qd %.3g of √(Q_ii Q_jj)\n",
              worst_phi, worst_qd);
}

#ifdef NDEBUG
// Timing, reported and not asserted (optimized builds only): process CPU time (std::clock), so
// that a loaded machine does not inflate it the way wall time would.
TEST(Pinson15Discretize, TimingReport) {
  const auto block = test::make_pinson("imu: hg9900\n");
  const NavSolution ref = dynamic_reference();
  auto cpu_us = [](std::clock_t from, int calls) {
    return 1e6 * static_cast<double>(std::clock() - from) / CLOCKS_PER_SEC / calls;
  };
  NavSolution moving = ref;
  for (bool split : {false, true}) {
    const int calls = 2000;
    const std::clock_t start = std::clock();
    for (int i = 0; i < calls; ++i) {
      moving.lat_rad = ref.lat_rad + 1e-7 * i;
      const DiscreteDynamics d = dynamics_of(*block, moving, 0.0, 1.0, split);
      ASSERT_EQ(d.Phi.rows(), 15);
    }
    std::printf("[discretize] generate_dynamics (split_noise=%d): %.2f µs CPU per call\n", split,
                cpu_us(start, calls));
  }
  const ContinuousModel model = *block->continuous_model(ref);
  const std::clock_t start = std::clock();
  for (int i = 0; i < 100; ++i) ASSERT_EQ(discretized(model, 1.0, false).Phi.rows(), 15);
  std::printf("[discretize] generic discretized() (Van Loan expm): %.2f µs CPU per call\n",
              cpu_us(start, 100));
}
#endif

TEST(Pinson15Discretize, LongStepsFallBackToTheExactExponential) {
  const auto block = test::make_pinson("imu: hg9900\n");
  const NavSolution ref = dynamic_reference();
  const DiscreteDynamics d = dynamics_of(*block, ref, 0.0, 600.0, false);
  const DiscreteDynamics exact = discretized(*block->continuous_model(ref), 600.0, false);
  // Beyond the series' step limit the block returns the exact exponential itself.
  EXPECT_EQ(d.Phi, exact.Phi);
  EXPECT_EQ(d.Qd, exact.Qd);
}

TEST(Pinson15Discretize, NoiseTermsSumToQdAndInitialTermsToP0) {
  const auto block = test::make_pinson(
      "imu: hg1700\ninitial_sigma: {position: [1, 2, 3], velocity: 0.1, tilt: [1e-4, 2e-4, 3e-4]}\n");
  const DiscreteDynamics d = dynamics_of(*block, dynamic_reference(), 0.0, 1.0, true);
  const std::vector<std::string> expected{"velocity_random_walk", "angle_random_walk",
                                          "accel_bias_drive", "gyro_bias_drive"};
  ASSERT_EQ(d.Qd_terms.size(), expected.size());
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(15, 15);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(d.Qd_terms[i].source, expected[i]);
    sum += d.Qd_terms[i].Q;
  }
  EXPECT_LE((sum - d.Qd).cwiseAbs().maxCoeff(), 1e-15 * d.Qd.cwiseAbs().maxCoeff());
  // The total comes from its own (Van Loan) series, the split terms from the Φ terms: two
  // evaluations that agree to rounding.
  const DiscreteDynamics unsplit = dynamics_of(*block, dynamic_reference(), 0.0, 1.0, false);
  std::printf("[discretize] Σ split terms vs unsplit Qd: %.3g of √(Q_ii Q_jj)\n", cov_error(unsplit.Qd, d.Qd));
  EXPECT_LT(cov_error(unsplit.Qd, d.Qd), 1e-14);
  EXPECT_EQ(unsplit.Phi, d.Phi);

  const std::vector<std::string> initial{"initial_position", "initial_velocity", "initial_tilt",
                                         "initial_accel_bias", "initial_gyro_bias"};
  const std::vector<NoiseTerm> terms = block->initial_covariance_terms();
  ASSERT_EQ(terms.size(), initial.size());
  Eigen::MatrixXd P0 = Eigen::MatrixXd::Zero(15, 15);
  for (std::size_t i = 0; i < terms.size(); ++i) {
    EXPECT_EQ(terms[i].source, initial[i]);
    P0 += terms[i].Q;
  }
  EXPECT_LE((P0 - block->initial_covariance()).cwiseAbs().maxCoeff(),
            1e-12 * block->initial_covariance().cwiseAbs().maxCoeff());
  // Defaults: biases at the IMU's steady-state σ (HG1700: 1 mg, 1 °/h).
  EXPECT_NEAR(std::sqrt(P0(9, 9)), 1e-3 * 9.80665, 1e-12);
  EXPECT_NEAR(std::sqrt(P0(14, 14)), M_PI / 180.0 / 3600.0, 1e-15);
  EXPECT_DOUBLE_EQ(std::sqrt(P0(2, 2)), 3.0);
}

TEST(Pinson15Discretize, ContinuousNoiseIsRotatedRandomWalkAndFogmDrive) {
  const auto block = test::make_pinson("imu: hg1700\n");
  const NavSolution ref = dynamic_reference();
  const ContinuousModel model = *block->continuous_model(ref);
  const ImuErrorModel imu = block->imu_model();
  const Eigen::Matrix3d C = ref.C_b_n;
  const Eigen::Matrix3d vrw = model.noise[0].Q.block<3, 3>(3, 3);
  const Eigen::Matrix3d arw = model.noise[1].Q.block<3, 3>(6, 6);
  EXPECT_TRUE(vrw.isApprox(
      C * imu.accel_random_walk_sigma.array().square().matrix().asDiagonal() * C.transpose(), 1e-14));
  EXPECT_TRUE(arw.isApprox(
      C * imu.gyro_random_walk_sigma.array().square().matrix().asDiagonal() * C.transpose(), 1e-14));
  // Nothing else in those terms.
  EXPECT_EQ(model.noise[0].Q.cwiseAbs().sum(), vrw.cwiseAbs().sum());
  EXPECT_EQ(model.noise[1].Q.cwiseAbs().sum(), arw.cwiseAbs().sum());
  EXPECT_DOUBLE_EQ(model.noise[2].Q(10, 10), 2.0 * std::pow(imu.accel_bias_sigma(1), 2) / 3600.0);
  EXPECT_DOUBLE_EQ(model.noise[3].Q(12, 12), 2.0 * std::pow(imu.gyro_bias_sigma(0), 2) / 3600.0);
}

}  // namespace
}  // namespace pntfuse::inertial
