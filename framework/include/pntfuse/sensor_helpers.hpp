#pragma once
// Helpers every measurement processor needs: locating the error states it touches by name among
// the blocks of its PluginContext, gathering and scattering them, Gaussian noise for simulate(),
// and completing a model from its nonlinear h(x). None of them allocates per call.
//
// Corrected reference: with δx = indicated − true, the state implied by the reference and an
// error estimate x is position p − δp (NED metres; earth::offset_position(reference, −δp)),
// velocity v − δv, attitude C_b^n = exp([ψ×]) Ĉ_b^n (the exact form of Ĉ = (I − [ψ×]) C,
// consistent with ψ = −log(Ĉ Cᵀ)), body rate ω̂_ib^b + δb_g.
#include <pntfuse/config.hpp>
#include <pntfuse/export.hpp>
#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/types.hpp>

#include <array>
#include <string>

namespace pntfuse {

using Index3 = std::array<int, 3>;  // column of each axis within the touched states; -1 when absent

// Where the INS error states live inside the INS error block: states named pos_n pos_e pos_d,
// vel_n vel_e vel_d, tilt_n tilt_e tilt_d, gyro_bias_x gyro_bias_y gyro_bias_z (pinson15_ned's).
struct InsStates {
  std::string label;
  int size = 0;  // number of states of the block
  Index3 pos{-1, -1, -1}, vel{-1, -1, -1}, tilt{-1, -1, -1}, gyro_bias{-1, -1, -1};
  bool has_gyro_bias() const { return gyro_bias[0] >= 0; }
};

enum InsNeeds : unsigned { kPosition = 1u, kVelocity = 2u, kTilt = 4u };

// The block named by the optional `ins_block` key, else the only block with inertial == true.
// Throws ConfigError on `ins_block` when it is unknown, missing, ambiguous, or lacks a state
// group in `needs` (a mask of InsNeeds).
PNTFUSE_SDK_API InsStates resolve_ins_block(const ConfigNode& config, const PluginContext& context,
                                            unsigned needs);

// A block named by a configuration key (e.g. `bias_block`) and one of its states.
struct NamedState {
  std::string label;
  int block_size = 0;  // number of states of the block
  int index = -1;      // column of the state within the block
};
// The block whose label is the value of `key`, which must hold a state named `state`; throws
// ConfigError on `key` otherwise.
PNTFUSE_SDK_API NamedState resolve_named_block(const ConfigNode& config, const std::string& key,
                                               const PluginContext& context, const std::string& state);

// The three entries of x at `index` (zero where index is -1).
PNTFUSE_SDK_API Eigen::Vector3d gather(const Eigen::VectorXd& x, const Index3& index);
// Adds a 3-column block J (rows x 3) into H at rows row0.., columns `index` (skips absent ones).
template <typename Derived>
void scatter_columns(Eigen::MatrixXd& H, int row0, const Index3& index, const Eigen::MatrixBase<Derived>& J) {
  for (int i = 0; i < 3; ++i)
    if (index[i] >= 0) H.block(row0, index[i], J.rows(), 1) += J.col(i);
}

// Optional 3-vector key (e.g. lever_arm_b), zero when absent.
PNTFUSE_SDK_API Eigen::Vector3d optional_vector3(const ConfigNode& config, const std::string& key);

// z_i += σ_i n_i with independent n_i ~ N(0, 1), one per entry of sigma (z the same size).
PNTFUSE_SDK_API void add_gaussian_noise(const Eigen::Ref<const Eigen::VectorXd>& sigma, Rng& rng,
                                        Eigen::Ref<Eigen::VectorXd> z);
// The same with one σ for every entry (the same draws as a sigma vector of that constant).
PNTFUSE_SDK_API void add_gaussian_noise(double sigma, Rng& rng, Eigen::Ref<Eigen::VectorXd> z);

// Completes a model whose z is the measurement as received: with a measurement (not covariance
// mode) z = measurement.z and h = processor.measurement_function(reference, x̂, x̂); without one,
// z and h empty.
PNTFUSE_SDK_API void set_measurement(const MeasurementProcessor& processor, const Measurement& measurement,
                                     const NavSolution& reference, const Eigen::VectorXd& x_touched,
                                     MeasurementModel& model);

}  // namespace pntfuse
