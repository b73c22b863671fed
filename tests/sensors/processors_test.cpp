// Measurement processors: H against numerical derivatives of the measurement function and of h recomputed from a
// corrected reference, independent constructions of the measurement from perturbed truths,
// simulate() statistics, configuration errors.
#include <pntfuse/value_calls.hpp>
#include "altitude.hpp"
#include "anomaly_map.hpp"
#include "body_velocity.hpp"
#include "magnetic_anomaly.hpp"
#include "ned_velocity.hpp"
#include "position.hpp"
#include "map_support.hpp"
#include "test_support.hpp"

#include <pntfuse/earth.hpp>

#include <cmath>
#include <cstdio>

namespace pntfuse {
namespace {

using namespace test;
using sensors::AltitudeProcessor;
using sensors::BodyVelocityProcessor;
using sensors::MagneticAnomalyProcessor;
using sensors::NedVelocityProcessor;
using sensors::PositionProcessor;

// The state implied by a reference and an error estimate (δx = indicated − true), built here from
// the definitions: position −δp in the local chart, v − δv, C = exp(ψ) Ĉ, ω + δb_g.
NavSolution corrected(const NavSolution& ref, const Eigen::VectorXd& x) {
  NavSolution c = ref;
  const double RN = earth::meridian_radius_m(ref.lat_rad) + ref.alt_m;
  const double RE = earth::transverse_radius_m(ref.lat_rad) + ref.alt_m;
  c.lat_rad = ref.lat_rad - x[0] / RN;
  c.lon_rad = ref.lon_rad - x[1] / (RE * std::cos(ref.lat_rad));
  c.alt_m = ref.alt_m + x[2];
  c.v_ned = ref.v_ned - x.segment<3>(3);
  c.C_b_n = exp_so3(x.segment<3>(6)) * ref.C_b_n;
  c.omega_ib_b = ref.omega_ib_b + x.segment<3>(12);
  return c;
}

// Largest |H − J| relative to the largest |H| entry (absolute floor 1e-9).
double discrepancy(const Eigen::MatrixXd& H, const Eigen::MatrixXd& J) {
  return (H - J).cwiseAbs().maxCoeff() / std::max(1e-3, H.cwiseAbs().maxCoeff());
}

Measurement covariance_mode(double t) {
  Measurement m;
  m.t_s = t;
  return m;
}

// Checks the contract common to all processors at one reference and estimate; returns the
// relative H discrepancy against central differences of the measurement function.
double check_model(const MeasurementProcessor& p, const NavSolution& ref, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& steps, Rng& rng) {
  const std::optional<Measurement> meas = simulated_by(p, ref, Eigen::VectorXd::Zero(x.size()), rng);
  EXPECT_TRUE(meas);
  const std::optional<MeasurementModel> model = model_of(p, *meas, ref, x);
  EXPECT_TRUE(model);
  const Eigen::Index m = model->R.rows();
  EXPECT_EQ(model->H.rows(), m);
  EXPECT_EQ(model->H.cols(), x.size());
  EXPECT_EQ(model->z.size(), m);
  EXPECT_TRUE(p.has_measurement_function());
  const auto h_of_x = [&](const Eigen::VectorXd& xi) { return h_of(p, ref, x, xi); };
  EXPECT_NEAR((model->h - h_of_x(x)).norm(), 0.0, 1e-12 * (1.0 + model->h.norm()));
  const Eigen::MatrixXd J = numerical_jacobian(h_of_x, x, steps);
  const double d = discrepancy(model->H, J);
  EXPECT_LT(d, 1e-6) << "H\n" << model->H << "\nnumerical\n" << J;
  // Covariance mode: same H and R, no z/h.
  const std::optional<MeasurementModel> cov = model_of(p, covariance_mode(ref.t_s), ref, x);
  EXPECT_TRUE(cov);
  EXPECT_EQ(cov->z.size(), 0);
  EXPECT_EQ(cov->h.size(), 0);
  EXPECT_TRUE(cov->H.isApprox(model->H, 1e-14) || (cov->H - model->H).norm() == 0.0);
  EXPECT_TRUE(cov->R.isApprox(model->R));
  return d;
}

// For processors whose h depends only on the corrected state: h(ref, x) equals h(corrected, 0),
// and H equals the numerical derivative of x ↦ h(corrected(ref, x), 0).
double check_against_corrected_reference(const MeasurementProcessor& p, const NavSolution& ref,
                                         const Eigen::VectorXd& x, Rng& rng) {
  const Measurement meas = *simulated_by(p, ref, Eigen::VectorXd::Zero(x.size()), rng);
  const MeasurementModel model = *model_of(p, meas, ref, x);
  const auto h_corrected = [&](const Eigen::VectorXd& xi) -> Eigen::VectorXd {
    return model_of(p, meas, corrected(ref, xi), Eigen::VectorXd::Zero(xi.size()))->h;
  };
  const double scale = 1.0 + model.h.norm();
  EXPECT_NEAR((h_corrected(x) - model.h).norm(), 0.0, 1e-9 * scale);
  const Eigen::MatrixXd J = numerical_jacobian(h_corrected, x, pinson_steps());
  const double d = discrepancy(model.H, J);
  EXPECT_LT(d, 1e-6) << "H\n" << model.H << "\nnumerical (corrected reference)\n" << J;
  return d;
}

TEST(Processors, JacobiansMatchCentralDifferences) {
  PositionProcessor gps, gps_lever;
  configure(gps, "sigma: [3, 4, 5]");
  configure(gps_lever, "sigma: 2\nlever_arm_b: [1.5, -0.7, -2.1]");
  AltitudeProcessor baro;
  configure(baro, "sigma: 1.5");
  NedVelocityProcessor vel;
  configure(vel, "sigma: [0.1, 0.2, 0.3]");
  BodyVelocityProcessor lidar, lidar_mounted;
  configure(lidar, "sigma: 0.03");
  configure(lidar_mounted, "sigma: [0.03, 0.04, 0.05]\nlever_arm_b: [2.0, 0.5, -1.0]\n"
                           "sensor_rotation_rpy_deg: [10, -25, 120]");
  const std::pair<const char*, const MeasurementProcessor*> cases[] = {
      {"position", &gps},          {"position+lever", &gps_lever},   {"altitude", &baro},
      {"ned_velocity", &vel},      {"body_velocity", &lidar},        {"body_velocity+mount", &lidar_mounted}};
  std::mt19937_64 rng(7);
  for (const auto& [name, p] : cases) {
    double worst = 0.0, worst_corrected = 0.0;
    for (int trial = 0; trial < 25; ++trial) {
      const NavSolution ref = random_reference(rng);
      const Eigen::VectorXd x = random_ins_error(rng);
      worst = std::max(worst, check_model(*p, ref, x, pinson_steps(), rng));
      if (std::string(name).rfind("position", 0) != 0)
        worst_corrected = std::max(worst_corrected, check_against_corrected_reference(*p, ref, x, rng));
    }
    std::printf("[ H check ] %-20s max relative |H - dh/dx| = %.2e (h_of_x)", name, worst);
    if (std::string(name).rfind("position", 0) != 0) std::printf(", %.2e (corrected reference)", worst_corrected);
    std::printf("\n");
  }
}

// Position: the innovation is a property of the physical situation, not of the reference chosen:
// z − h at (ref, x) equals z − h at (corrected(ref, x), 0) up to the second-order chart change.
TEST(Processors, PositionInnovationIndependentOfReference) {
  PositionProcessor gps;
  configure(gps, "sigma: 2\nlever_arm_b: [1.5, -0.7, -2.1]");
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 25; ++trial) {
    const NavSolution ref = random_reference(rng);
    Eigen::VectorXd x = random_ins_error(rng);
    x.head<3>() *= 0.05;  // ~5 m: chart curvature terms ~|δp|²/R ≈ 4e-6 m
    const Measurement meas = *simulated_by(gps, ref, Eigen::VectorXd::Zero(15), rng);
    const MeasurementModel a = *model_of(gps, meas, ref, x);
    const MeasurementModel b = *model_of(gps, meas, corrected(ref, x), Eigen::VectorXd::Zero(15));
    EXPECT_NEAR(((a.z - a.h) - (b.z - b.h)).norm(), 0.0, 2e-5);
  }
}

// Independent construction: an indicated solution built from a known truth by the error
// definitions of the Pinson block (ned_offset_m from the truth, C_ind = exp(−[ψ×]) C_true); the
// noise-free truth measurement must equal h(reference = indicated, x = true error), and
// z − h(0) must match H(0) x to second order.
TEST(Processors, IndependentTruthPerturbation) {
  std::mt19937_64 rng(3);
  BodyVelocityProcessor lidar;
  configure(lidar, "sigma: 1.0e-9\nlever_arm_b: [2.0, 0.5, -1.0]\nsensor_rotation_rpy_deg: [0, 0, 90]");
  AltitudeProcessor baro;
  configure(baro, "sigma: 1.0e-9");
  NedVelocityProcessor vel;
  configure(vel, "sigma: 1.0e-9");
  for (int trial = 0; trial < 20; ++trial) {
    const NavSolution truth = random_reference(rng);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(15);
    const Eigen::Vector3d psi(uniform(rng, -1e-3, 1e-3), uniform(rng, -1e-3, 1e-3), uniform(rng, -1e-3, 1e-3));
    const Eigen::Vector3d dv(uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5));
    const Eigen::Vector3d dbg(uniform(rng, -1e-4, 1e-4), uniform(rng, -1e-4, 1e-4), uniform(rng, -1e-4, 1e-4));
    NavSolution ind = truth;
    ind.lat_rad += 2e-5;
    ind.lon_rad -= 3e-5;
    ind.alt_m += 7.0;
    ind.v_ned += dv;
    ind.C_b_n = exp_so3(-psi) * truth.C_b_n;
    ind.omega_ib_b -= dbg;  // INS rate = measured − indicated bias; δb_g = indicated − true bias
    x.head<3>() = earth::ned_offset_m(truth.lat_rad, truth.lon_rad, truth.alt_m, ind.lat_rad, ind.lon_rad, ind.alt_m);
    x.segment<3>(3) = dv;
    x.segment<3>(6) = -log_so3(ind.C_b_n * truth.C_b_n.transpose());
    x.segment<3>(12) = dbg;
    ASSERT_NEAR((x.segment<3>(6) - psi).norm(), 0.0, 1e-12);

    // Doppler LiDAR measured directly: sensor x = body y (yaw 90°), sensor y = −body x.
    const Eigen::Matrix3d C_n_b = truth.C_b_n.transpose();
    const Eigen::Vector3d l_b(2.0, 0.5, -1.0);
    const Eigen::Vector3d omega_eb_b = truth.omega_ib_b - C_n_b * earth::omega_ie_n(truth.lat_rad);
    const Eigen::Vector3d u_b = C_n_b * truth.v_ned + omega_eb_b.cross(l_b);
    const Eigen::Vector3d z_lidar(u_b.y(), -u_b.x(), u_b.z());
    const MeasurementModel m = *model_of(lidar, covariance_mode(0), ind, Eigen::VectorXd::Zero(15));
    // h_of_x at the true error: exact up to the dropped latitude dependence of ω_ie in the
    // lever-arm term, |ω_ie| |Δlat| |l| = 7.3e-5 · 2e-5 · 2.3 ≈ 3.4e-9 m/s.
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(15);
    EXPECT_NEAR((h_of(lidar, ind, zero, x) - z_lidar).norm(), 0.0, 1.2 * 7.3e-5 * 2e-5 * l_b.norm());
    const Eigen::Vector3d dz = z_lidar - h_of(lidar, ind, zero, zero);
    const Eigen::Vector3d linear = m.H * x;
    EXPECT_LT((dz - linear).norm(), 2e-3 * linear.norm()) << dz.transpose() << " vs " << linear.transpose();

    // Barometer: x_pos_d = −(ĥ − h) so h(x) recovers the true height exactly.
    const MeasurementModel b = *model_of(baro, covariance_mode(0), ind, Eigen::VectorXd::Zero(15));
    EXPECT_NEAR(h_of(baro, ind, zero, x)[0], truth.alt_m, 1e-9);
    EXPECT_NEAR(x[2], -7.0, 1e-12);
    EXPECT_EQ(b.H(0, 2), 1.0);
    // NED velocity.
    const MeasurementModel v = *model_of(vel, covariance_mode(0), ind, Eigen::VectorXd::Zero(15));
    EXPECT_NEAR((h_of(vel, ind, zero, x) - truth.v_ned).norm(), 0.0, 1e-12);
  }
}

// GPS: indicated position offset from the truth; z (truth antenna) − h(x_true) ≈ 0 up to the
// second-order difference between the charts at the truth and at the indicated position.
TEST(Processors, PositionRecoversTruthAntenna) {
  std::mt19937_64 rng(5);
  PositionProcessor gps;
  configure(gps, "sigma: 1.0e-9\nlever_arm_b: [0.0, 0.0, -3.0]");  // antenna 3 m above the IMU
  for (int trial = 0; trial < 20; ++trial) {
    NavSolution truth = random_reference(rng);
    truth.C_b_n = dcm_from_euler(0.0, 0.0, uniform(rng, -3, 3));  // level: antenna straight up
    const Eigen::Vector3d psi(uniform(rng, -1e-3, 1e-3), uniform(rng, -1e-3, 1e-3), uniform(rng, -1e-3, 1e-3));
    NavSolution ind = truth;
    ind.lat_rad += 1e-6;
    ind.lon_rad += 2e-6;
    ind.alt_m -= 4.0;
    ind.C_b_n = exp_so3(-psi) * truth.C_b_n;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(15);
    x.head<3>() = earth::ned_offset_m(truth.lat_rad, truth.lon_rad, truth.alt_m, ind.lat_rad, ind.lon_rad, ind.alt_m);
    x.segment<3>(6) = psi;
    Measurement meas;
    meas.z = Eigen::Vector3d(truth.lat_rad, truth.lon_rad, truth.alt_m + 3.0);  // level: l_n = (0, 0, −3)
    const MeasurementModel m = *model_of(gps, meas, ind, x);
    // Charts at the truth and at the indicated position differ at second order, ~|δp|²/R.
    EXPECT_NEAR((m.z - m.h).norm(), 0.0, 4.0 * x.head<3>().squaredNorm() / 6.3e6);
    // A tilt ψ_n about north moves a 3 m up-pointing antenna 3 ψ_n east (ψ × l_n), and ψ_e
    // moves it 3 ψ_e north... with the opposite sign: l_n = (0, 0, −3), ψ × l_n = (−3ψ_e, 3ψ_n, 0).
    const MeasurementModel m0 = *model_of(gps, meas, truth, Eigen::VectorXd::Zero(15));
    EXPECT_NEAR(m0.H(1, 6), 3.0, 1e-12);
    EXPECT_NEAR(m0.H(0, 7), -3.0, 1e-12);
    EXPECT_EQ(m0.H(0, 0), -1.0);
  }
}

// Per-axis mean and std of (z − h(truth)) over N draws.
void check_statistics(const std::string& name, const MeasurementProcessor& p, const NavSolution& truth,
                      const Eigen::VectorXd& true_touched, const Eigen::VectorXd& sigma) {
  constexpr int N = 4000;
  Rng rng(std::hash<std::string>{}(name));  // a different stream per sensor
  const int m = static_cast<int>(sigma.size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(m), sum_sq = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < N; ++i) {
    const Measurement meas = *simulated_by(p, truth, true_touched, rng);
    Eigen::VectorXd x = true_touched;
    x.head(15).setZero();  // the truth has no INS error
    const MeasurementModel model = *model_of(p, meas, truth, x);
    const Eigen::VectorXd r = model.z - model.h;
    sum += r;
    sum_sq += r.cwiseProduct(r);
  }
  const Eigen::VectorXd mean = sum / N;
  const Eigen::VectorXd std = ((sum_sq / N - mean.cwiseProduct(mean)) * N / (N - 1.0)).cwiseSqrt();
  for (int k = 0; k < m; ++k) {
    EXPECT_LT(std::abs(mean[k]), 4.0 * sigma[k] / std::sqrt(double(N))) << name << " axis " << k;
    EXPECT_NEAR(std[k] / sigma[k], 1.0, 0.05) << name << " axis " << k;
    std::printf("[ simulate ] %-16s axis %d: mean/(σ/√N) = %+.2f, std/σ = %.4f\n", name.c_str(), k,
                mean[k] / (sigma[k] / std::sqrt(double(N))), std[k] / sigma[k]);
  }
}

TEST(Processors, SimulateStatistics) {
  std::mt19937_64 rng(9);
  const NavSolution truth = random_reference(rng);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(15);
  PositionProcessor gps;
  configure(gps, "sigma: [3, 4, 5]\nlever_arm_b: [1.5, -0.7, -2.1]");
  check_statistics("position", gps, truth, zero, Eigen::Vector3d(3, 4, 5));
  AltitudeProcessor baro;
  configure(baro, "sigma: 1.5");
  check_statistics("altitude", baro, truth, zero, Eigen::VectorXd::Constant(1, 1.5));
  NedVelocityProcessor vel;
  configure(vel, "sigma: [0.1, 0.2, 0.3]");
  check_statistics("ned_velocity", vel, truth, zero, Eigen::Vector3d(0.1, 0.2, 0.3));
  BodyVelocityProcessor lidar;
  configure(lidar, "sigma: [0.03, 0.04, 0.05]\nlever_arm_b: [2, 0.5, -1]\nsensor_rotation_rpy_deg: [10, -25, 120]");
  check_statistics("body_velocity", lidar, truth, zero, Eigen::Vector3d(0.03, 0.04, 0.05));
}

TEST(MagneticAnomaly, JacobianMatchesCentralDifferences) {
  ScratchDir dir;
  const std::filesystem::path map = write_smooth_map(dir);
  for (const char* method : {"bicubic", "bilinear"}) {
    MagneticAnomalyProcessor mag;
    configure(mag, "sigma: 5\nbias_block: map_bias\ninterpolation: " + std::string(method) + "\nmap: " + map.string());
    ASSERT_EQ(mag.block_labels(), (std::vector<std::string>{"ins", "map_bias"}));
    std::mt19937_64 rng(13);
    Eigen::VectorXd steps(16);
    steps << pinson_steps(), 1e-6;
    double worst = 0.0, worst_corrected = 0.0;
    for (int trial = 0; trial < 40; ++trial) {
      const NavSolution ref = on_map_reference(rng);
      Eigen::VectorXd x(16);
      x << random_ins_error(rng), uniform(rng, -20, 20);
      const std::optional<MeasurementModel> model = model_of(mag, covariance_mode(0), ref, x);
      ASSERT_TRUE(model);
      // Bilinear is only piecewise smooth: keep the stencil inside one cell.
      if (std::string(method) == "bilinear") steps.head<2>().setConstant(1e-4);
      const Eigen::MatrixXd J =
          numerical_jacobian([&](const Eigen::VectorXd& xi) { return h_of(mag, ref, x, xi); }, x, steps);
      worst = std::max(worst, discrepancy(model->H, J));
      EXPECT_LT(discrepancy(model->H, J), 1e-6) << model->H << "\n" << J;
      EXPECT_EQ(model->H(0, 15), 1.0);
      // h from the corrected reference with a zero estimate (bias stays an explicit state).
      const auto h_corrected = [&](const Eigen::VectorXd& xi) -> Eigen::VectorXd {
        Eigen::VectorXd x0 = Eigen::VectorXd::Zero(16);
        x0[15] = xi[15];
        Measurement meas;
        meas.z = Eigen::VectorXd::Zero(1);
        return model_of(mag, meas, corrected(ref, xi.head(15)), x0)->h;
      };
      Measurement meas;
      meas.z = Eigen::VectorXd::Zero(1);
      EXPECT_NEAR(h_corrected(x)[0], model_of(mag, meas, ref, x)->h[0], 1e-9);
      const Eigen::MatrixXd Jc = numerical_jacobian(h_corrected, x, steps);
      worst_corrected = std::max(worst_corrected, discrepancy(model->H, Jc));
      EXPECT_LT(discrepancy(model->H, Jc), 1e-6);
    }
    std::printf("[ H check ] magnetic %-10s max relative |H - dh/dx| = %.2e (h_of_x), %.2e (corrected reference)\n",
                method, worst, worst_corrected);
  }
}

// Independent construction: a planar map with known gradients in nT per metre north/east.
// An INS that is 1 m north of the truth predicts the map value 1 m north: H on pos_n = −∂map/∂N.
TEST(MagneticAnomaly, PlanarMapGivesGradientWithConventionSign) {
  ScratchDir dir;
  const double gn = 0.08, ge = -0.05;  // nT/m
  const std::filesystem::path map = write_smooth_map(dir, gn, ge);
  MagneticAnomalyProcessor mag;
  configure(mag, "sigma: 5\nmap: " + map.string());
  ASSERT_EQ(mag.block_labels(), std::vector<std::string>{"ins"});
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    const NavSolution ref = on_map_reference(rng);
    const MeasurementModel m = *model_of(mag, covariance_mode(0), ref, Eigen::VectorXd::Zero(15));
    // The map is planar in lat/lon: gn, ge are per metre at 45°N; at the reference latitude a
    // degree has (R_N + h), (R_E + h) cos L metres.
    const double lat0 = 45.0 * M_PI / 180.0;
    const double gn_ref = gn * (earth::meridian_radius_m(lat0) + 300.0) / (earth::meridian_radius_m(ref.lat_rad) + 300.0);
    const double ge_ref = ge * (earth::transverse_radius_m(lat0) + 300.0) * std::cos(lat0) /
                          ((earth::transverse_radius_m(ref.lat_rad) + 300.0) * std::cos(ref.lat_rad));
    EXPECT_NEAR(m.H(0, 0), -gn_ref, 1e-12);
    EXPECT_NEAR(m.H(0, 1), -ge_ref, 1e-12);
    EXPECT_NEAR(m.H(0, 1), -ge, 1e-3 * std::abs(ge));
    EXPECT_EQ(m.H.rightCols(13).cwiseAbs().maxCoeff(), 0.0);
    // A true position 500 m south/200 m west of the reference (x = +500 N, +200 E) reads less/more.
    Eigen::VectorXd x = Eigen::VectorXd::Zero(15);
    x[0] = 500.0;
    x[1] = 200.0;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(15);
    EXPECT_NEAR(h_of(mag, ref, zero, x)[0] - h_of(mag, ref, zero, zero)[0], -gn_ref * 500.0 - ge_ref * 200.0, 1e-9);
  }
}

TEST(MagneticAnomaly, OffMapAndNodataAreSkipped) {
  ScratchDir dir;
  const std::filesystem::path map = write_smooth_map(dir);
  MagneticAnomalyProcessor mag;
  configure(mag, "sigma: 5\nbias_block: map_bias\nmap: " + map.string());
  Rng rng(1);
  NavSolution s;
  s.alt_m = 300.0;
  s.lat_rad = 46.0 * M_PI / 180.0;  // north of the map
  s.lon_rad = -75.0 * M_PI / 180.0;
  EXPECT_FALSE(model_of(mag, covariance_mode(0), s, Eigen::VectorXd::Zero(16)));
  EXPECT_FALSE(simulated_by(mag, s, Eigen::VectorXd::Zero(16), rng));
  // Row 10, column 10 is NODATA: its centre, and an estimate pointing there from on-map.
  const anomaly::Grid grid = anomaly::read_esri_ascii(map);
  s.lat_rad = (grid.lat_of_row_deg(10) + 0.0003) * M_PI / 180.0;
  s.lon_rad = (grid.lon_of_col_deg(10) - 0.0004) * M_PI / 180.0;
  EXPECT_FALSE(model_of(mag, covariance_mode(0), s, Eigen::VectorXd::Zero(16)));
  EXPECT_FALSE(simulated_by(mag, s, Eigen::VectorXd::Zero(16), rng));
  s.lon_rad = (grid.lon_of_col_deg(20)) * M_PI / 180.0;  // 10 cells east: fine
  EXPECT_TRUE(model_of(mag, covariance_mode(0), s, Eigen::VectorXd::Zero(16)));
  ASSERT_TRUE(simulated_by(mag, s, Eigen::VectorXd::Zero(16), rng));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(16);
  x[1] = 10 * 0.002 * M_PI / 180.0 * 6.4e6 * std::cos(s.lat_rad);  // estimate: truth 10 cells west
  EXPECT_FALSE(model_of(mag, covariance_mode(0), s, x));
}

TEST(MagneticAnomaly, SimulateStatisticsIncludeBias) {
  ScratchDir dir;
  const std::filesystem::path map = write_smooth_map(dir);
  MagneticAnomalyProcessor mag;
  configure(mag, "sigma: 7\nbias_block: map_bias\nmap: " + map.string());
  std::mt19937_64 rng(19);
  Eigen::VectorXd touched = Eigen::VectorXd::Zero(16);
  touched[15] = 42.0;  // the bias realization is part of the truth measurement
  check_statistics("magnetic_anomaly", mag, on_map_reference(rng), touched, Eigen::VectorXd::Constant(1, 7.0));
}

// ConfigError naming the key, for each processor.
template <class P>
std::string config_error_key(const std::string& yaml, PluginContext context = pinson_context()) {
  P p;
  try {
    configure(p, yaml, std::move(context));
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(e.key()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("/tmp/scenario.yaml:"), std::string::npos) << e.what();
    return e.key();
  }
  ADD_FAILURE() << "no ConfigError for: " << yaml;
  return "";
}

TEST(Processors, ConfigErrorsNameTheKey) {
  EXPECT_EQ(config_error_key<PositionProcessor>("sigma: -1"), "sigma");
  EXPECT_EQ(config_error_key<PositionProcessor>("sigma: [1, 2]"), "sigma");
  EXPECT_EQ(config_error_key<PositionProcessor>("sigma: 1\nlever_arm_b: [1, 2]"), "lever_arm_b");
  EXPECT_EQ(config_error_key<PositionProcessor>("sigma: 1\nins_block: nope"), "ins_block");
  EXPECT_EQ(config_error_key<PositionProcessor>("{}"), "sigma");
  EXPECT_EQ(config_error_key<AltitudeProcessor>("sigma: -0.5"), "sigma");
  EXPECT_EQ(config_error_key<AltitudeProcessor>("sigma: [1, 2]"), "sigma");
  EXPECT_EQ(config_error_key<NedVelocityProcessor>("sigma: [0.1, 0.1, -0.1]"), "sigma");
  EXPECT_EQ(config_error_key<NedVelocityProcessor>("sigma: [0.1, 0.1, 0.1, 0.1]"), "sigma");
  EXPECT_EQ(config_error_key<BodyVelocityProcessor>("sigma: 0.03\nsensor_rotation_rpy_deg: [1, 2]"),
            "sensor_rotation_rpy_deg");
  EXPECT_EQ(config_error_key<BodyVelocityProcessor>("sigma: abc"), "sigma");
  // No inertial block / two of them / a block without velocity states.
  PluginContext none = pinson_context();
  none.blocks[0].inertial = false;
  EXPECT_EQ(config_error_key<NedVelocityProcessor>("sigma: 1", none), "ins_block");
  PluginContext two = pinson_context();
  two.blocks.push_back({"ins2", "pinson15_ned", pinson15_names(), true});
  EXPECT_EQ(config_error_key<NedVelocityProcessor>("sigma: 1", two), "ins_block");
  EXPECT_EQ(config_error_key<NedVelocityProcessor>("sigma: 1\nins_block: map_bias", two), "ins_block");
  NedVelocityProcessor ok;
  configure(ok, "sigma: 1\nins_block: ins2", two);
  EXPECT_EQ(ok.block_labels(), std::vector<std::string>{"ins2"});

  ScratchDir dir;
  const std::filesystem::path map = write_smooth_map(dir);
  EXPECT_EQ(config_error_key<MagneticAnomalyProcessor>("sigma: -5\nmap: " + map.string()), "sigma");
  EXPECT_EQ(config_error_key<MagneticAnomalyProcessor>("sigma: 5\nmap: missing_map.asc"), "map");
  EXPECT_EQ(config_error_key<MagneticAnomalyProcessor>("sigma: 5\nmap: " + map.string() + "\nbias_block: nope"),
            "bias_block");
  EXPECT_EQ(config_error_key<MagneticAnomalyProcessor>("sigma: 5\nmap: " + map.string() + "\nbias_block: ins"),
            "bias_block");
  EXPECT_EQ(config_error_key<MagneticAnomalyProcessor>("sigma: 5\nmap: " + map.string() + "\ninterpolation: cubic"),
            "interpolation");
}

// Relative map paths resolve against the scenario file's directory.
TEST(MagneticAnomaly, MapPathRelativeToScenario) {
  ScratchDir dir;
  write_smooth_map(dir);
  MagneticAnomalyProcessor mag;
  mag.attach(pinson_context());
  EXPECT_NO_THROW(mag.configure(parse_config("sigma: 5\nmap: smooth.asc", (dir / "scenario.yaml").string())));
}

}  // namespace
}  // namespace pntfuse
