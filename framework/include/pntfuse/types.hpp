#pragma once
// Value types shared by every plugin interface.
//
// Error-state sign convention used throughout pntfuse (Titterton & Weston, 2nd ed., §12.3):
//   δx = indicated (INS / estimate) − true.
//   Tilt ψ (NED, rad) is defined by C_b^n(indicated) = (I − [ψ×]) C_b^n(true).
#include <pntfuse/export.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <random>
#include <string>
#include <vector>

namespace pntfuse {

// Nominal navigation solution about which models are linearized: the truth in covariance
// mode, the (corrected) INS solution in Monte Carlo mode. Fixed-size members are 3-vectors and
// 3x3 matrices only, which Eigen never over-aligns, so the struct is safe across the boundary.
struct NavSolution {
  double t_s = 0.0;
  double lat_rad = 0.0;   // geodetic latitude, WGS-84
  double lon_rad = 0.0;   // longitude
  double alt_m = 0.0;     // height above the WGS-84 ellipsoid
  Eigen::Vector3d v_ned = Eigen::Vector3d::Zero();        // velocity wrt Earth, NED, m/s
  Eigen::Matrix3d C_b_n = Eigen::Matrix3d::Identity();    // body (x fwd, y right, z down) to NED
  Eigen::Vector3d f_ned = Eigen::Vector3d::Zero();        // specific force resolved in NED, m/s²
  Eigen::Vector3d omega_ib_b = Eigen::Vector3d::Zero();   // body rate wrt inertial, body axes, rad/s
};

// One noise source's share of a covariance-like matrix. `source` is a short name unique within
// the block or processor (e.g. "velocity_random_walk"); the host prefixes the plugin label.
struct NoiseTerm {
  std::string source;
  Eigen::MatrixXd Q;  // n x n, symmetric positive semi-definite
};

// dx/dt = F x + w, E[w(t) w(τ)ᵀ] = Qc δ(t−τ), Qc = Σ noise[i].Q.
struct ContinuousModel {
  Eigen::MatrixXd F;             // n x n, 1/s
  std::vector<NoiseTerm> noise;  // spectral densities, each n x n
};

// y = f(x), written into y (resized by the callee only when its size differs). The engine hands
// strategies its nonlinear joint functions in this form: no allocation, no type erasure per call.
class PNTFUSE_SDK_API VectorFunction {
 public:
  virtual ~VectorFunction();
  virtual void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& y) const = 0;
};

// x(t_to) = Φ x(t_from) + w_d, E[w_d w_dᵀ] = Qd.
// A block's generate_dynamics() writes into the host's workspace: Phi and Qd arrive n x n (the
// previous interval's values, to be overwritten), Qd_terms with the previous call's entries, so
// assigning same-size values allocates nothing.
struct DiscreteDynamics {
  Eigen::MatrixXd Phi;                // n x n
  Eigen::MatrixXd Qd;                 // n x n
  std::vector<NoiseTerm> Qd_terms;    // per-source split of Qd (Σ Q == Qd); filled only when requested
  // Joint models only (set by the engine when a block has nonlinear dynamics): x ↦ f(x) over the
  // whole state; null means x ↦ Φ x. Blocks leave it null.
  const VectorFunction* propagate = nullptr;
};

// A sensor measurement at time t_s. In covariance mode z is empty (no mean is carried).
struct Measurement {
  double t_s = 0.0;
  Eigen::VectorXd z;
};

// Linearized measurement model over the blocks a processor touches, concatenated in the
// order of MeasurementProcessor::block_labels(). Innovation = z − h. generate_model() writes
// into the host's per-processor workspace, which holds that processor's previous model.
struct MeasurementModel {
  Eigen::VectorXd z;   // m; empty in covariance mode
  Eigen::VectorXd h;   // m; predicted measurement at the reference corrected by the estimate; empty in covariance mode
  Eigen::MatrixXd H;   // m x n_touched, ∂h/∂x at the estimate
  Eigen::MatrixXd R;   // m x m, measurement noise covariance
  // Joint models only (set by the engine from MeasurementProcessor::measurement_function()):
  // the nonlinear h over the whole state (N → m), for sigma-point strategies; null means
  // h + H (x − x̂). Processors leave it null.
  const VectorFunction* h_of_x = nullptr;
};

// Random source handed to simulate(). One stream per Monte Carlo run; never shared across threads.
using Rng = std::mt19937_64;

}  // namespace pntfuse
