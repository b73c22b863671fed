#pragma once
// pntfuse conformance kit: GoogleTest checks a plugin author runs on their own plugin.
//
//   #include <pntfuse/testing/conformance.hpp>
//   TEST(MyProcessor, Conforms) {
//     const auto ins = pntfuse::testing::reference_inertial_block("ins");  // pinson15_ned
//     auto p = pntfuse::testing::make_configured<MyProcessor>(
//         "sigma: 2", "sensor", {pntfuse::testing::block_info(*ins, "pinson15_ned")});
//     pntfuse::testing::ProcessorChecks checks;
//     checks.probes.push_back({reference, {}, {}});
//     pntfuse::testing::check_measurement_processor(*p, checks);  // sign/frame check against `ins`
//   }
//
// Every failed check is a non-fatal GoogleTest failure naming the plugin label, the check and
// the numbers. Link pntfuse::conformance (it brings GoogleTest and pntfuse::sdk).
#include <pntfuse/sdk.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pntfuse::testing {

// What a processor or strategy sees of `block` (label, state names, inertial flag).
BlockInfo block_info(const StateBlock& block, const std::string& plugin_name = "under_test");

// The pinson15_ned state block installed with this SDK (HG1700 errors; initial σ 3, 3, 5 m,
// 0.1 m/s, 1, 1, 3 mrad), labelled `label`, loaded like the host loads it: from
// $PNTFUSE_PLUGIN_PATH, then <prefix>/lib/pntfuse/plugins beside libpntfuse_sdk.so. The
// default INS block of the sign/frame check. Throws std::runtime_error when it cannot be loaded.
std::shared_ptr<const StateBlock> reference_inertial_block(const std::string& label = "ins");
// INS errors of realistic size in its 15 states (indicated − true): 12, −7, 3 m; 0.4, −0.3,
// 0.1 m/s; 2, −1.5, 4 mrad; accelerometer biases ~1 mg; gyro biases ~1 °/h.
Eigen::VectorXd reference_inertial_error();

// Creates T, attaches a context (label, blocks) and configures it from YAML text.
// A ConfigError propagates, so a valid configuration that is rejected fails the test.
template <class T>
std::unique_ptr<T> make_configured(const std::string& yaml, const std::string& label = "under_test",
                                   std::vector<BlockInfo> blocks = {}) {
  auto plugin = std::make_unique<T>();
  PluginContext context;
  context.label = label;
  context.blocks = std::move(blocks);
  plugin->attach(std::move(context));
  plugin->configure(parse_config(yaml, "<conformance>"));
  return plugin;
}

// ---- (a) MeasurementProcessor ----------------------------------------------------------------

// One point at which the processor is examined.
struct ProcessorProbe {
  NavSolution truth;               // truth for simulate() and linearization reference
  Eigen::VectorXd x_touched;       // estimate handed to generate_model (empty: zeros)
  Eigen::VectorXd true_touched;    // true values of the touched states for simulate() (empty: zeros;
                                   // entries of INS error blocks must be zero)
};

struct ProcessorChecks {
  std::vector<ProcessorProbe> probes;
  // Central-difference step per touched state (size n_touched), or empty for `default_step`.
  Eigen::VectorXd step;
  double default_step = 1e-3;
  // |H − H_numerical|_ij ≤ jacobian_rel_tol · max_j |H_numerical|_ij (row scale) + jacobian_abs_tol.
  double jacobian_rel_tol = 1e-5;
  double jacobian_abs_tol = 1e-12;
  // simulate() statistics: N draws of the innovation z − h about the truth and the true touched
  // states (the model's z may re-express the measurement about the reference); mean within 4σ/√N, std within std_rel_tol
  // (0: 5/√(2N), five standard errors of a sample std), correlations within 5/√N of R's.
  int simulate_samples = 2000;
  double std_rel_tol = 0.0;
  std::uint64_t seed = 20240601;
  // Sign/frame convention check, whenever the processor touches an INS error block: the truth
  // is displaced by `inertial_error` (that block's states, via InertialErrorModel::correct) and
  // the innovation z − h at (reference = displaced truth, estimate = inertial_error) must equal
  // the one at the truth within convention_tol_sigma · √R_ii (second-order terms only).
  // inertial_block null: reference_inertial_block() under the label of the processor's inertial
  // block, whose state names must then be pinson15_ned's. inertial_error empty:
  // reference_inertial_error() (sized for pinson15_ned).
  const StateBlock* inertial_block = nullptr;
  Eigen::VectorXd inertial_error;
  double convention_tol_sigma = 0.05;
};

// Sizes (block_labels() against the context's blocks, H, R, h, z), H against central differences
// of measurement_function and of h(x̂), h == measurement_function(x̂), covariance-mode model (empty z) equal in H and R,
// generate_model/simulate into used workspaces equal to fresh calls,
// R symmetric positive definite, simulate() statistics, the convention check, and concurrent
// const calls returning the serial results.
void check_measurement_processor(const MeasurementProcessor& processor,
                                 const ProcessorChecks& checks);

// ---- (b) StateBlock --------------------------------------------------------------------------

struct BlockChecks {
  std::vector<NavSolution> references;  // linearization points for the dynamics
  double dt_s = 1.0;
  int rk4_steps = 200;                  // fine RK4 steps over dt_s for Φ̇ = FΦ, Ṗ = FP + PFᵀ + Qc
  // Φ: |ΔΦ_ij| ≤ tol·(|Φ_ij| + s_i/s_j) with s = √diag(P0 + Qd) (state scales);
  // Qd: |ΔQd_ij| ≤ tol·√(Qd_ii Qd_jj) + tol·max|Qd|·1e-9.
  double rel_tol = 1e-6;
};

// state_names() unique and sized like Φ, initial covariance and its terms (sizes, symmetric
// PSD, Σ terms == P0, unique sources), generate_dynamics() (sizes, Qd symmetric PSD,
// Σ Qd_terms == Qd, split and unsplit agree, a NaN-filled workspace overwritten like a fresh
// one), with nonlinear dynamics Φ against central differences of propagate_state(), and, when
// continuous_model() exists, Φ and Qd against an RK4 integral of the continuous model.
void check_state_block(const StateBlock& block, const BlockChecks& checks);

// ---- (c) configuration -----------------------------------------------------------------------

struct BadConfig {
  std::string yaml;  // a complete configuration node that must be rejected
  std::string key;   // the dotted key the ConfigError must name (e.g. "sigma", "initial_sigma.tilt")
};

using PluginFactory = std::function<std::unique_ptr<Plugin>()>;

// For each case: a fresh plugin from `make`, attach(context), configure(yaml) must throw
// ConfigError whose key() is `key` (or ends with ".key") and whose message names it.
void expect_config_rejected(const PluginFactory& make, const PluginContext& context,
                            const std::vector<BadConfig>& cases);

template <class T>
void expect_config_rejected(const std::vector<BadConfig>& cases, std::vector<BlockInfo> blocks = {},
                            const std::string& label = "under_test") {
  PluginContext context;
  context.label = label;
  context.blocks = std::move(blocks);
  expect_config_rejected([] { return std::unique_ptr<Plugin>(std::make_unique<T>()); }, context,
                         cases);
}

// ---- (d) FusionStrategy ----------------------------------------------------------------------

struct StrategyChecks {
  int block_a_states = 4;
  int block_b_states = 3;
  int measurements = 2;
  std::uint64_t seed = 7;
  double rel_tol = 1e-8;
};

// On a fresh, configured strategy with linear models: add_block (layout, x0, P0), propagate
// (Φx, ΦPΦᵀ + Qd), update with z (Kalman gain, innovation, S, x⁺, P⁺ of the closed form) and
// without z (covariance mode: P⁺ only, estimate unchanged), remove_block (the rest of P kept);
// then the same on its clone() (which must have no states and the same label).
void check_fusion_strategy(FusionStrategy& strategy, const StrategyChecks& checks = {});

}  // namespace pntfuse::testing
