#pragma once
// pinson15_ned: the 15-state Pinson error model of a strapdown INS mechanized in NED.
//
// States (order, units):
//   0-2   pos_n pos_e pos_d      position error, metres N/E/D at the true position
//                                (δN = δL (R_N+h), δE = δλ (R_E+h) cos L, δD = −δh; earth::ned_offset_m)
//   3-5   vel_n vel_e vel_d      velocity error, m/s NED
//   6-8   tilt_n tilt_e tilt_d   tilt ψ, rad NED: C_b^n(indicated) = (I − [ψ×]) C_b^n(true)
//   9-11  accel_bias_x..z        accelerometer bias error, m/s², body axes
//   12-14 gyro_bias_x..z         gyro bias error, rad/s, body axes
// All errors are indicated − true. The bias states are the error of the INS's bias estimate:
// δb = b̂ − b, with b̂ what the INS subtracts from the raw IMU output (f_used = f_raw − b̂), so the
// specific-force error is δf = −δb_a and the rate error δω = −δb_g. Each true bias is a FOGM
// (σ, τ); the INS is expected to decay its estimate b̂ with the same τ between corrections, so
// that δḃ = −δb/τ + w holds exactly.
//
// Configuration (docs/models/pinson15.md "Configuration"):
//   imu: hg9900 | hg1700 | {accel_random_walk_sigma (m/s/√s), gyro_random_walk_sigma (rad/√s),
//        accel_bias_sigma (m/s²), accel_bias_tau (s), gyro_bias_sigma (rad/s), gyro_bias_tau (s)}
//        each field a scalar or a 3-list (body x, y, z).
//   initial_sigma: {position (m), velocity (m/s), tilt (rad), accel_bias (m/s²), gyro_bias (rad/s)}
//        each optional, scalar or 3-list; defaults: position, velocity, tilt 0; biases the IMU
//        model's steady-state σ.
//
// Error dynamics: Titterton & Weston 2nd ed. §12.3.1-12.3.3, eqs (12.6) attitude, (12.11)
// velocity, (12.14)-(12.17) position; Groves 2nd ed. §14.2.4 (14.64)-(14.71), rewritten for the
// tilt ψ (= −δψ of Groves' attitude error) and for position errors in metres. The full first-order
// Jacobian is kept: latitude derivatives of R_N, R_E, ω_ie, ω_en and of gravity, and the height
// dependence of gravity (the unstable vertical channel, +2g/R on pos_d). See pinson15_ned.cpp.
#include "imu_presets.hpp"

#include <pntfuse/state_block.hpp>

#include <Eigen/Core>

namespace pntfuse::inertial {

using Matrix15d = Eigen::Matrix<double, 15, 15>;

class Pinson15Ned final : public StateBlock, public InertialErrorModel {
 public:
  static constexpr int kStates = 15;

  void configure(const ConfigNode& config) override;

  std::vector<std::string> state_names() const override;
  Eigen::MatrixXd initial_covariance() const override;
  std::vector<NoiseTerm> initial_covariance_terms() const override;
  std::optional<ContinuousModel> continuous_model(const NavSolution& reference) const override;
  // Taylor / Van Loan series on the block structure of F (see pinson15_ned.cpp; with
  // split_noise the per-source Qd come from the Φ series' own terms); falls back to the exact
  // discretize() for steps over 10 s, a series that does not converge, or an F outside the
  // structure.
  void generate_dynamics(const NavSolution& reference, double t_from_s, double t_to_s, bool split_noise,
                         DiscreteDynamics& out) const override;
  const InertialErrorModel* inertial() const override { return this; }

  ImuErrorModel imu_model() const override { return imu_; }
  Eigen::VectorXd error_state(const InertialState& indicated,
                              const InertialState& truth) const override;
  // Position: lat −= x_n/(R_N+h), lon −= x_e/((R_E+h) cos L), alt += x_d; velocity −= x_v;
  // C_b^n ← exp([ψ×]) C_b^n; accel_bias −= x_ba; gyro_bias −= x_bg (all at the indicated point).
  void correct(InertialState& indicated, const Eigen::VectorXd& x) const override;

  // Continuous error dynamics F (1/s) about `reference` (uses lat, alt, v_ned, C_b_n, f_ned).
  Matrix15d error_dynamics(const NavSolution& reference) const;
  // Continuous noise spectral densities, in the order velocity_random_walk, angle_random_walk,
  // accel_bias_drive, gyro_bias_drive.
  std::vector<NoiseTerm> noise_terms(const Eigen::Matrix3d& C_b_n) const;

 private:
  ImuErrorModel imu_;
  Eigen::Matrix<double, 15, 1> initial_sigma_ = Eigen::Matrix<double, 15, 1>::Zero();
};

}  // namespace pntfuse::inertial
