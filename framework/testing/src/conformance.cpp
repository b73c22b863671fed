#include <pntfuse/testing/conformance.hpp>
#include <pntfuse/value_calls.hpp>

#include <pntfuse/runtime/plugin_loader.hpp>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <thread>

namespace pntfuse::testing {

namespace {

std::string show(const Eigen::MatrixXd& M) {
  std::ostringstream out;
  out << M.format(Eigen::IOFormat(6, 0, ", ", "; ", "", "", "[", "]"));
  return out.str();
}

double max_abs(const Eigen::MatrixXd& M) { return M.size() ? M.cwiseAbs().maxCoeff() : 0.0; }

bool expect_size(const std::string& what, const Eigen::MatrixXd& M, Eigen::Index rows,
                 Eigen::Index cols) {
  if (M.rows() == rows && M.cols() == cols) return true;
  ADD_FAILURE() << what << " is " << M.rows() << " x " << M.cols() << ", expected " << rows
                << " x " << cols;
  return false;
}

// Symmetric and positive semi-definite (definite when `definite`), judged on the correlation
// form D M D with D = diag(1/√M_ii), so states of very different units weigh alike.
void expect_covariance(const std::string& what, const Eigen::MatrixXd& M, bool definite) {
  const Eigen::Index n = M.rows();
  if (M.cols() != n) {
    ADD_FAILURE() << what << " is not square";
    return;
  }
  const double floor = 1e-12 * max_abs(M);
  Eigen::VectorXd scale(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(M(i, i) >= 0.0) || (definite && !(M(i, i) > 0.0))) {
      ADD_FAILURE() << what << ": diagonal element " << i << " is " << M(i, i) << ", expected "
                    << (definite ? "> 0" : ">= 0") << "; " << what << " = " << show(M);
      return;
    }
    scale(i) = M(i, i) > 0.0 ? 1.0 / std::sqrt(M(i, i)) : 0.0;
  }
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < i; ++j) {
      const double tol = 1e-9 * std::sqrt(M(i, i) * M(j, j)) + floor;
      if (std::abs(M(i, j) - M(j, i)) > tol) {
        ADD_FAILURE() << what << " is not symmetric: (" << i << "," << j << ") = " << M(i, j)
                      << " but (" << j << "," << i << ") = " << M(j, i);
        return;
      }
      if ((M(i, i) == 0.0 || M(j, j) == 0.0) && std::abs(M(i, j)) > floor) {
        ADD_FAILURE() << what << ": (" << i << "," << j << ") = " << M(i, j)
                      << " with a zero variance on the diagonal (not PSD)";
        return;
      }
    }
  const Eigen::MatrixXd C = scale.asDiagonal() * (0.5 * (M + M.transpose())) * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C, Eigen::EigenvaluesOnly);
  const double min_eig = n ? eig.eigenvalues().minCoeff() : 0.0;
  if (definite ? !(min_eig > 1e-12) : !(min_eig >= -1e-9))
    ADD_FAILURE() << what << " is not positive " << (definite ? "definite" : "semi-definite")
                  << ": smallest eigenvalue of its correlation form " << min_eig << "; " << what
                  << " = " << show(M);
}

// |A − B|_ij ≤ tol·√(B_ii B_jj) + 1e-12·max|B|: for sums of covariance terms.
void expect_covariance_near(const std::string& what, const Eigen::MatrixXd& A,
                            const Eigen::MatrixXd& B, double tol) {
  if (!expect_size(what, A, B.rows(), B.cols())) return;
  const double floor = 1e-12 * max_abs(B);
  for (Eigen::Index i = 0; i < B.rows(); ++i)
    for (Eigen::Index j = 0; j < B.cols(); ++j) {
      const double bound = tol * std::sqrt(std::abs(B(i, i) * B(j, j))) + floor;
      if (std::abs(A(i, j) - B(i, j)) > bound) {
        ADD_FAILURE() << what << ": element (" << i << "," << j << ") is " << A(i, j)
                      << ", expected " << B(i, j) << " (tolerance " << bound << ")";
        return;
      }
    }
}

// Elementwise |A − B| ≤ tol·max(1, max|B|), for matrices of one unit.
void expect_near(const std::string& what, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                 double tol) {
  if (!expect_size(what, A, B.rows(), B.cols())) return;
  const double bound = tol * std::max(1.0, max_abs(B));
  const double err = max_abs(A - B);
  if (!(err <= bound))
    ADD_FAILURE() << what << " differs by " << err << " (tolerance " << bound << ")\n  got      "
                  << show(A) << "\n  expected " << show(B);
}

void expect_unique(const std::string& what, const std::vector<std::string>& names) {
  std::set<std::string> seen;
  for (const std::string& name : names) {
    if (name.empty()) ADD_FAILURE() << what << ": empty name";
    if (!seen.insert(name).second) ADD_FAILURE() << what << ": '" << name << "' appears twice";
  }
}

Eigen::MatrixXd sum_of(const std::vector<NoiseTerm>& terms, Eigen::Index n,
                       const std::string& what) {
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(n, n);
  std::vector<std::string> sources;
  for (const NoiseTerm& term : terms) {
    sources.push_back(term.source);
    if (!expect_size(what + " term '" + term.source + "'", term.Q, n, n)) continue;
    expect_covariance(what + " term '" + term.source + "'", term.Q, false);
    sum += term.Q;
  }
  expect_unique(what + " sources", sources);
  return sum;
}

// ∂f/∂x by central differences, f: n → m.
Eigen::MatrixXd central_jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                 const Eigen::VectorXd& x, const Eigen::VectorXd& step) {
  Eigen::MatrixXd J;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd plus = x, minus = x;
    plus(j) += step(j);
    minus(j) -= step(j);
    const Eigen::VectorXd d = (f(plus) - f(minus)) / (2.0 * step(j));
    if (J.size() == 0) J.resize(d.size(), x.size());
    J.col(j) = d;
  }
  return J;
}

void expect_jacobian(const std::string& what, const Eigen::MatrixXd& H,
                     const Eigen::MatrixXd& numerical, const ProcessorChecks& checks) {
  if (!expect_size(what, numerical, H.rows(), H.cols())) return;
  for (Eigen::Index i = 0; i < H.rows(); ++i) {
    const double bound =
        checks.jacobian_rel_tol * numerical.row(i).cwiseAbs().maxCoeff() + checks.jacobian_abs_tol;
    for (Eigen::Index j = 0; j < H.cols(); ++j)
      if (!(std::abs(H(i, j) - numerical(i, j)) <= bound)) {
        ADD_FAILURE() << "H(" << i << "," << j << ") = " << H(i, j) << " but " << what << " gives "
                      << numerical(i, j) << " (tolerance " << bound << ")\n  H         " << show(H)
                      << "\n  numerical " << show(numerical);
        return;
      }
  }
}

struct TouchedLayout {
  int size = 0;
  std::vector<std::pair<std::string, int>> offsets;  // label → offset in x_touched
};

bool touched_layout(const MeasurementProcessor& processor, TouchedLayout* layout) {
  const std::vector<std::string> labels = processor.block_labels();
  expect_unique("block_labels()", labels);
  if (labels.empty()) {
    ADD_FAILURE() << "block_labels() is empty";
    return false;
  }
  for (const std::string& label : labels) {
    const auto& blocks = processor.context().blocks;
    const auto it = std::find_if(blocks.begin(), blocks.end(),
                                 [&](const BlockInfo& b) { return b.label == label; });
    if (it == blocks.end()) {
      ADD_FAILURE() << "block_labels() names '" << label << "', which is not among the blocks of "
                    << "the context the processor was attached with";
      return false;
    }
    layout->offsets.emplace_back(label, layout->size);
    layout->size += static_cast<int>(it->state_names.size());
  }
  return true;
}

// The INS block of the sign/frame check and the error it is displaced by; block null when the
// processor touches no inertial block or (reported) none can be had.
struct Convention {
  std::shared_ptr<const StateBlock> reference;  // owns `block` when it is the reference one
  const StateBlock* block = nullptr;
  Eigen::VectorXd error;
};

Convention convention_of(const MeasurementProcessor& processor, const ProcessorChecks& checks) {
  Convention c;
  c.block = checks.inertial_block;
  if (!c.block) {
    const BlockInfo* ins = nullptr;
    for (const std::string& label : processor.block_labels())
      for (const BlockInfo& b : processor.context().blocks)
        if (!ins && b.inertial && b.label == label) ins = &b;
    if (!ins) return c;
    try {
      c.reference = reference_inertial_block(ins->label);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "the processor touches the inertial block '" << ins->label
                    << "', but the sign/frame check cannot load its reference: " << e.what();
      return c;
    }
    if (c.reference->state_names() != ins->state_names) {
      ADD_FAILURE() << "the processor's inertial block '" << ins->label << "' (" << ins->plugin
                    << ") does not have the states of the reference inertial block pinson15_ned:"
                    << " set ProcessorChecks::inertial_block (and inertial_error) to yours";
      c.reference.reset();
      return c;
    }
    c.block = c.reference.get();
  }
  c.error = checks.inertial_error.size() ? checks.inertial_error : reference_inertial_error();
  return c;
}

void check_processor_probe(const MeasurementProcessor& processor, const ProcessorChecks& checks,
                           const Convention& convention, const TouchedLayout& layout,
                           const ProcessorProbe& probe) {
  const int n = layout.size;
  const Eigen::VectorXd x_hat = probe.x_touched.size() ? probe.x_touched : Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd x_true =
      probe.true_touched.size() ? probe.true_touched : Eigen::VectorXd::Zero(n);
  if (x_hat.size() != n || x_true.size() != n) {
    ADD_FAILURE() << "probe x_touched/true_touched have " << x_hat.size() << "/" << x_true.size()
                  << " entries, the touched blocks " << n;
    return;
  }
  Eigen::VectorXd step = checks.step.size() ? checks.step : Eigen::VectorXd::Constant(n, checks.default_step);
  if (step.size() != n) {
    ADD_FAILURE() << "ProcessorChecks::step has " << step.size() << " entries, expected " << n;
    return;
  }

  Rng rng(checks.seed);
  const std::optional<Measurement> measurement = simulated_by(processor, probe.truth, x_true, rng);
  if (!measurement) {
    ADD_FAILURE() << "simulate() returned no measurement at the probe";
    return;
  }
  if (measurement->z.size() == 0) {
    ADD_FAILURE() << "simulate() returned an empty z";
    return;
  }
  const auto model_at = [&](const Measurement& meas, const NavSolution& reference,
                            const Eigen::VectorXd& x) {
    std::optional<MeasurementModel> model = model_of(processor, meas, reference, x);
    if (!model) throw std::runtime_error("generate_model() returned false (no model)");
    return *model;
  };
  MeasurementModel model;
  try {
    model = model_at(*measurement, probe.truth, x_hat);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "at the probe estimate: " << e.what();
    return;
  }
  // The model's z may be the measurement re-expressed about the reference (e.g. a position fix
  // as a NED offset); only z − h is compared with simulated noise.
  const Eigen::Index m = model.H.rows();
  const bool sizes_ok = m > 0 && expect_size("H", model.H, m, n) && expect_size("R", model.R, m, m) &&
                        expect_size("h", model.h, m, 1) && expect_size("z", model.z, m, 1);
  if (!sizes_ok) {
    if (m == 0) ADD_FAILURE() << "H has no rows";
    return;
  }
  expect_covariance("R", model.R, true);

  // Covariance mode: no z, same H and R.
  MeasurementModel covariance_model;
  try {
    covariance_model = model_at(Measurement{measurement->t_s, Eigen::VectorXd()}, probe.truth, x_hat);
    if (covariance_model.z.size() != 0) ADD_FAILURE() << "covariance-mode model has a z";
    expect_near("covariance-mode H", covariance_model.H, model.H, 1e-12);
    expect_near("covariance-mode R", covariance_model.R, model.R, 1e-12);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "covariance mode (empty z): " << e.what();
  }

  // H against central differences of h(x̂) and of h_of_x.
  try {
    const auto h_of_estimate = [&](const Eigen::VectorXd& x) { return model_at(*measurement, probe.truth, x).h; };
    expect_jacobian("central differences of h(x̂)", model.H,
                    central_jacobian(h_of_estimate, x_hat, step), checks);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "near the probe estimate: " << e.what();
  }
  if (processor.has_measurement_function()) {
    try {
      const Eigen::VectorXd h = h_of(processor, probe.truth, x_hat, x_hat);
      if (expect_size("measurement_function(x̂)", h, m, 1))
        expect_near("measurement_function(x̂) against h", h, model.h, 1e-9);
      const auto h_of_x = [&](const Eigen::VectorXd& x) { return h_of(processor, probe.truth, x_hat, x); };
      expect_jacobian("central differences of measurement_function", model.H, central_jacobian(h_of_x, x_hat, step),
                      checks);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "measurement_function near the probe estimate: " << e.what();
    }
  }

  // The host hands generate_model() and simulate() a workspace holding an earlier result (of
  // another size, or garbage): every entry must be written, as into a fresh one.
  {
    MeasurementModel reused;
    reused.H = Eigen::MatrixXd::Constant(m, n, std::nan(""));
    reused.R = Eigen::MatrixXd::Constant(m, m, std::nan(""));
    reused.z = Eigen::VectorXd::Constant(m + 1, std::nan(""));
    reused.h = Eigen::VectorXd::Constant(m + 1, std::nan(""));
    if (!processor.generate_model(*measurement, probe.truth, x_hat, reused))
      ADD_FAILURE() << "generate_model() into a used workspace returned false";
    else if (reused.H != model.H || reused.R != model.R || reused.z != model.z || reused.h != model.h)
      ADD_FAILURE() << "generate_model() into a workspace holding an earlier model differs from a fresh one "
                       "(an entry left unwritten?)";
    if (!processor.generate_model(Measurement{measurement->t_s, Eigen::VectorXd()}, probe.truth, x_hat, reused))
      ADD_FAILURE() << "covariance-mode generate_model() into a used workspace returned false";
    else if (reused.z.size() != 0 || reused.h.size() != 0)
      ADD_FAILURE() << "covariance-mode generate_model() into a used workspace left z or h from the earlier model";
    Rng rng_fresh(checks.seed + 1), rng_reused(checks.seed + 1);
    Measurement fresh, used{-1.0, Eigen::VectorXd::Constant(m + 2, std::nan(""))};
    const bool ok_fresh = processor.simulate(probe.truth, x_true, rng_fresh, fresh);
    const bool ok_used = processor.simulate(probe.truth, x_true, rng_reused, used);
    if (ok_fresh != ok_used || (ok_fresh && (fresh.z != used.z || fresh.t_s != used.t_s)))
      ADD_FAILURE() << "simulate() into a workspace holding an earlier measurement differs from a fresh one";
  }

  // simulate() against R: innovations z − h of simulated measurements about the truth with the
  // true touched states, i.e. the measurement noise alone.
  const int N = checks.simulate_samples;
  Eigen::MatrixXd residuals(m, N);
  MeasurementModel truth_model;
  try {
    truth_model = model_at(*measurement, probe.truth, x_true);
    for (int k = 0; k < N; ++k) {
      const std::optional<Measurement> z = simulated_by(processor, probe.truth, x_true, rng);
      if (!z) throw std::runtime_error("simulate() draw " + std::to_string(k) + " returned no measurement");
      const MeasurementModel draw = model_at(*z, probe.truth, x_true);
      if (draw.z.size() != m || draw.h.size() != m) throw std::runtime_error("a draw's model has a wrong size");
      residuals.col(k) = draw.z - draw.h;
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "at the true touched states: " << e.what();
    return;
  }
  const Eigen::VectorXd mean = residuals.rowwise().mean();
  const Eigen::MatrixXd centred = residuals.colwise() - mean;
  const Eigen::MatrixXd cov = centred * centred.transpose() / (N - 1);
  const double std_tol = checks.std_rel_tol > 0 ? checks.std_rel_tol : 5.0 / std::sqrt(2.0 * N);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double sigma = std::sqrt(model.R(i, i));
    EXPECT_LE(std::abs(mean(i)), 4.0 * sigma / std::sqrt(double(N)))
        << "mean of the simulated innovations z − h, component " << i << ", over " << N << " draws";
    EXPECT_NEAR(std::sqrt(cov(i, i)) / sigma, 1.0, std_tol)
        << "std of the simulated innovations z − h, component " << i << " (σ from R = " << sigma << ")";
    for (Eigen::Index j = 0; j < i; ++j) {
      const double rho = cov(i, j) / std::sqrt(cov(i, i) * cov(j, j));
      const double rho_R = model.R(i, j) / std::sqrt(model.R(i, i) * model.R(j, j));
      EXPECT_NEAR(rho, rho_R, 5.0 / std::sqrt(double(N)))
          << "correlation of simulated components " << i << ", " << j << " against R";
    }
  }

  // Sign and frame convention: displacing the reference by a known INS error and handing the
  // same error as the estimate must give back the prediction at the truth.
  if (convention.block) {
    const InertialErrorModel* ins = convention.block->inertial();
    const std::string label = convention.block->label();
    const auto it = std::find_if(layout.offsets.begin(), layout.offsets.end(),
                                 [&](const auto& p) { return p.first == label; });
    const Eigen::VectorXd& dx = convention.error;
    if (!ins || it == layout.offsets.end() || dx.size() != convention.block->num_states()) {
      ADD_FAILURE() << "convention check needs inertial_block with inertial() among block_labels()"
                    << " and inertial_error of its size";
      return;
    }
    InertialState truth_state;
    truth_state.nav = probe.truth;
    InertialState indicated = truth_state;
    ins->correct(indicated, -dx);
    const Eigen::VectorXd error = ins->error_state(indicated, truth_state);
    for (Eigen::Index i = 0; i < dx.size(); ++i)
      EXPECT_NEAR(error(i), dx(i), 1e-2 * std::abs(dx(i)) + 1e-12)
          << "error_state(correct(truth, −δx), truth) should give back δx, state " << i;
    Eigen::VectorXd x_est = x_true;
    x_est.segment(it->second, dx.size()) = dx;
    try {
      const MeasurementModel displaced = model_at(*measurement, indicated.nav, x_est);
      const Eigen::VectorXd innovation = displaced.z - displaced.h;
      const Eigen::VectorXd innovation_at_truth = truth_model.z - truth_model.h;
      for (Eigen::Index i = 0; i < m; ++i)
        EXPECT_NEAR(innovation(i), innovation_at_truth(i),
                    checks.convention_tol_sigma * std::sqrt(model.R(i, i)))
            << "innovation z − h at (reference = truth displaced by δx, estimate δx) against "
            << "that at the truth, component " << i
            << ": wrong sign, unit or frame of an INS error state?";
    } catch (const std::exception& e) {
      ADD_FAILURE() << "at the displaced reference: " << e.what();
    }
  }

  // Monte Carlo calls const methods from several threads at once: they must not share state.
  std::vector<MeasurementModel> concurrent(4);
  std::vector<std::thread> threads;
  for (MeasurementModel& out : concurrent)
    threads.emplace_back([&] {
      for (int k = 0; k < 20; ++k) {
        const std::optional<MeasurementModel> mm = model_of(processor, *measurement, probe.truth, x_hat);
        if (mm) out = *mm;
      }
    });
  for (std::thread& t : threads) t.join();
  for (const MeasurementModel& out : concurrent)
    if (out.H != model.H || out.h != model.h || out.z != model.z || out.R != model.R)
      ADD_FAILURE() << "generate_model() from concurrent threads differs from the serial result";
}

}  // namespace

std::shared_ptr<const StateBlock> reference_inertial_block(const std::string& label) {
  static const char* const kConfig =
      "imu: hg1700\n"
      "initial_sigma: {position: [3, 3, 5], velocity: 0.1, tilt: [1.0e-3, 1.0e-3, 3.0e-3]}\n";
  try {
    runtime::PluginLoader loader(null_logger());
    return loader.open("pinson15_ned", PluginKind::state_block)
        ->create<StateBlock>(PluginContext{label, &null_logger(), {}},
                             parse_config(kConfig, "<reference inertial block>"));
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("reference inertial block: ") + e.what() +
                             " (install pntfuse's plugins or name their directory in PNTFUSE_PLUGIN_PATH)");
  }
}

Eigen::VectorXd reference_inertial_error() {
  Eigen::VectorXd dx(15);
  dx << 12.0, -7.0, 3.0,        // position, m
      0.4, -0.3, 0.1,           // velocity, m/s
      2.0e-3, -1.5e-3, 4.0e-3,  // tilt, rad
      1.0e-3, -2.0e-3, 5.0e-4,  // accel bias, m/s²
      5.0e-6, -3.0e-6, 4.0e-6;  // gyro bias, rad/s
  return dx;
}

BlockInfo block_info(const StateBlock& block, const std::string& plugin_name) {
  BlockInfo info;
  info.label = block.label();
  info.plugin = plugin_name;
  info.state_names = block.state_names();
  info.inertial = block.inertial() != nullptr;
  return info;
}

void check_measurement_processor(const MeasurementProcessor& processor,
                                 const ProcessorChecks& checks) {
  SCOPED_TRACE("measurement processor '" + processor.label() + "'");
  TouchedLayout layout;
  if (!touched_layout(processor, &layout)) return;
  if (checks.probes.empty()) ADD_FAILURE() << "ProcessorChecks::probes is empty";
  const Convention convention = convention_of(processor, checks);
  for (std::size_t k = 0; k < checks.probes.size(); ++k) {
    SCOPED_TRACE("probe " + std::to_string(k));
    check_processor_probe(processor, checks, convention, layout, checks.probes[k]);
  }
}

namespace {

// Φ against a reference, entry by entry: |ΔΦ_ij| ≤ tol·(|ref_ij| + s_i/s_j) with s the states'
// scales; the first entry outside is reported, naming the reference (`source` "... gives").
void expect_phi_near(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& reference, const Eigen::VectorXd& scale,
                     const std::vector<std::string>& names, double tol, const char* source) {
  const Eigen::Index n = Phi.rows();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double bound = tol * (std::abs(reference(i, j)) + scale(i) / scale(j));
      if (!(std::abs(Phi(i, j) - reference(i, j)) <= bound)) {
        ADD_FAILURE() << "Phi(" << names[i] << ", " << names[j] << ") = " << Phi(i, j) << " but " << source << " "
                      << reference(i, j) << " (tolerance " << bound << ")";
        return;
      }
    }
}

}  // namespace

void check_state_block(const StateBlock& block, const BlockChecks& checks) {
  SCOPED_TRACE("state block '" + block.label() + "'");
  const std::vector<std::string> names = block.state_names();
  const Eigen::Index n = static_cast<Eigen::Index>(names.size());
  if (n == 0) {
    ADD_FAILURE() << "state_names() is empty";
    return;
  }
  expect_unique("state_names()", names);

  const Eigen::MatrixXd P0 = block.initial_covariance();
  if (!expect_size("initial_covariance()", P0, n, n)) return;
  expect_covariance("initial_covariance()", P0, false);
  expect_covariance_near("sum of initial_covariance_terms()",
                         sum_of(block.initial_covariance_terms(), n, "initial_covariance_terms()"),
                         P0, 1e-9);

  if (checks.references.empty()) ADD_FAILURE() << "BlockChecks::references is empty";
  for (std::size_t k = 0; k < checks.references.size(); ++k) {
    SCOPED_TRACE("reference " + std::to_string(k));
    const NavSolution& ref = checks.references[k];
    const double dt = checks.dt_s;
    const DiscreteDynamics dyn = dynamics_of(block, ref, ref.t_s, ref.t_s + dt, true);
    if (!expect_size("Phi", dyn.Phi, n, n) || !expect_size("Qd", dyn.Qd, n, n)) continue;
    expect_covariance("Qd", dyn.Qd, false);
    expect_covariance_near("sum of Qd_terms", sum_of(dyn.Qd_terms, n, "Qd_terms"), dyn.Qd, 1e-9);
    if (dyn.Qd_terms.empty() && max_abs(dyn.Qd) > 0)
      ADD_FAILURE() << "generate_dynamics(split_noise = true) returned no Qd_terms";
    const DiscreteDynamics unsplit = dynamics_of(block, ref, ref.t_s, ref.t_s + dt, false);
    expect_near("Phi without split_noise", unsplit.Phi, dyn.Phi, 1e-12);
    expect_covariance_near("Qd without split_noise", unsplit.Qd, dyn.Qd, 1e-12);
    // Into the host's workspace holding garbage of the right size: every entry must be written.
    DiscreteDynamics reused;
    reused.Phi = Eigen::MatrixXd::Constant(n, n, std::nan(""));
    reused.Qd = Eigen::MatrixXd::Constant(n, n, std::nan(""));
    reused.Qd_terms = dyn.Qd_terms;
    for (NoiseTerm& term : reused.Qd_terms) term.Q.setConstant(std::nan(""));
    block.generate_dynamics(ref, ref.t_s, ref.t_s + dt, true, reused);
    if (reused.Phi != dyn.Phi || reused.Qd != dyn.Qd || reused.Qd_terms.size() != dyn.Qd_terms.size())
      ADD_FAILURE() << "generate_dynamics() into a workspace holding an earlier model differs from a fresh one "
                       "(an entry left unwritten?)";
    else
      for (std::size_t t = 0; t < dyn.Qd_terms.size(); ++t)
        if (reused.Qd_terms[t].Q != dyn.Qd_terms[t].Q || reused.Qd_terms[t].source != dyn.Qd_terms[t].source)
          ADD_FAILURE() << "generate_dynamics() into a used workspace: Qd term " << t << " differs from a fresh one";

    // Nonlinear dynamics: Φ must be the Jacobian of propagate_state() at the error-state origin
    // (central differences, steps of 1e-6 of each state's initial σ).
    if (block.has_nonlinear_dynamics()) {
      Eigen::VectorXd step(n);
      for (Eigen::Index i = 0; i < n; ++i) step(i) = 1e-6 * (P0(i, i) > 0 ? std::sqrt(P0(i, i)) : 1.0);
      const auto f = [&](const Eigen::VectorXd& x) {
        Eigen::VectorXd y;
        block.propagate_state(ref, ref.t_s, ref.t_s + dt, x, y);
        if (y.size() != n) throw std::runtime_error("propagate_state returned " + std::to_string(y.size()) + " states");
        return y;
      };
      try {
        expect_phi_near(dyn.Phi, central_jacobian(f, Eigen::VectorXd::Zero(n), step), step, names, checks.rel_tol,
                        "central differences of propagate_state give");
      } catch (const std::exception& e) {
        ADD_FAILURE() << "propagate_state: " << e.what();
      }
    }

    const std::optional<ContinuousModel> model = block.continuous_model(ref);
    if (!model) continue;
    if (!expect_size("F", model->F, n, n)) continue;
    Eigen::MatrixXd Qc = Eigen::MatrixXd::Zero(n, n);
    for (const NoiseTerm& term : model->noise) {
      if (!expect_size("Qc term '" + term.source + "'", term.Q, n, n)) return;
      expect_covariance("Qc term '" + term.source + "'", term.Q, false);
      Qc += term.Q;
    }
    // RK4 of Φ̇ = FΦ, Ṗ = FP + PFᵀ + Qc from Φ(0) = I, P(0) = 0: P(Δt) = Qd.
    const Eigen::MatrixXd& F = model->F;
    Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n), P = Eigen::MatrixXd::Zero(n, n);
    const double h = dt / checks.rk4_steps;
    const auto dP = [&](const Eigen::MatrixXd& X) -> Eigen::MatrixXd {
      return F * X + X * F.transpose() + Qc;
    };
    for (int s = 0; s < checks.rk4_steps; ++s) {
      const Eigen::MatrixXd k1 = F * Phi, l1 = dP(P);
      const Eigen::MatrixXd k2 = F * (Phi + 0.5 * h * k1), l2 = dP(P + 0.5 * h * l1);
      const Eigen::MatrixXd k3 = F * (Phi + 0.5 * h * k2), l3 = dP(P + 0.5 * h * l2);
      const Eigen::MatrixXd k4 = F * (Phi + h * k3), l4 = dP(P + h * l3);
      Phi += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      P += h / 6.0 * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
    }
    Eigen::VectorXd scale(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double v = P0(i, i) + P(i, i);
      scale(i) = v > 0 ? std::sqrt(v) : 1.0;
    }
    expect_phi_near(dyn.Phi, Phi, scale, names, checks.rel_tol, "the RK4 integral of F gives");
    expect_covariance_near("Qd against the RK4 integral of FP + PFᵀ + Qc", dyn.Qd, P,
                           checks.rel_tol);
  }
}

void expect_config_rejected(const PluginFactory& make, const PluginContext& context,
                            const std::vector<BadConfig>& cases) {
  for (const BadConfig& bad : cases) {
    SCOPED_TRACE("configuration {" + bad.yaml + "} expected to be rejected naming '" + bad.key + "'");
    std::unique_ptr<Plugin> plugin = make();
    plugin->attach(context);
    try {
      plugin->configure(parse_config(bad.yaml, "<bad-config>"));
      ADD_FAILURE() << "configure() accepted it";
    } catch (const ConfigError& e) {
      const std::string& key = e.key();
      const bool names_key =
          key == bad.key || (key.size() > bad.key.size() &&
                             key.compare(key.size() - bad.key.size() - 1, std::string::npos,
                                         "." + bad.key) == 0);
      EXPECT_TRUE(names_key) << "ConfigError names key '" << key << "': " << e.what();
      EXPECT_NE(std::string(e.what()).find(bad.key), std::string::npos) << e.what();
      EXPECT_EQ(e.where().rfind("<bad-config>", 0), 0u)
          << "ConfigError location '" << e.where() << "' does not name the file";
    } catch (const std::exception& e) {
      ADD_FAILURE() << "configure() threw something other than ConfigError: " << e.what();
    }
  }
}

namespace {

// The closed-form checks of check_fusion_strategy on one fresh (state-empty) strategy.
void exercise_strategy(FusionStrategy& strategy, const StrategyChecks& checks) {
  if (strategy.num_states() != 0) {
    ADD_FAILURE() << "the strategy already holds " << strategy.num_states() << " states";
    return;
  }
  const int na = checks.block_a_states, nb = checks.block_b_states, N = na + nb;
  const int m = checks.measurements;
  Rng rng(checks.seed);
  std::normal_distribution<double> normal;
  const auto random = [&](int rows, int cols) {
    Eigen::MatrixXd M(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) M(i, j) = normal(rng);
    return M;
  };
  const auto spd = [&](int size) -> Eigen::MatrixXd {
    const Eigen::MatrixXd A = random(size, size);
    return A * A.transpose() / size + 0.5 * Eigen::MatrixXd::Identity(size, size);
  };

  const Eigen::VectorXd xa = random(na, 1), xb = random(nb, 1);
  const Eigen::MatrixXd Pa = spd(na), Pb = spd(nb);
  strategy.add_block("a", xa, Pa);
  strategy.add_block("b", xb, Pb);
  Eigen::VectorXd x(N);
  x << xa, xb;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(N, N);
  P.topLeftCorner(na, na) = Pa;
  P.bottomRightCorner(nb, nb) = Pb;
  expect_near("estimate after add_block", strategy.estimate(), x, checks.rel_tol);
  expect_near("covariance after add_block", strategy.covariance(), P, checks.rel_tol);

  DiscreteDynamics joint;
  joint.Phi = Eigen::MatrixXd::Identity(N, N) + 0.2 * random(N, N);
  joint.Qd = 0.1 * spd(N);
  strategy.propagate(joint);
  x = joint.Phi * x;
  P = joint.Phi * P * joint.Phi.transpose() + joint.Qd;
  expect_near("estimate after propagate (Φ x)", strategy.estimate(), x, checks.rel_tol);
  expect_near("covariance after propagate (Φ P Φᵀ + Qd)", strategy.covariance(), P, checks.rel_tol);

  MeasurementModel model;
  model.H = random(m, N);
  model.R = 0.3 * spd(m);
  model.h = model.H * x + random(m, 1);  // prediction at the estimate (any offset)
  model.z = model.h + random(m, 1);
  const Eigen::MatrixXd S = model.H * P * model.H.transpose() + model.R;
  const Eigen::MatrixXd K = P * model.H.transpose() * S.inverse();
  const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(N, N) - K * model.H;
  const UpdateResult result = strategy.update(model);
  expect_near("gain K = P Hᵀ S⁻¹", result.K, K, checks.rel_tol);
  expect_near("innovation z − h", result.innovation, model.z - model.h, checks.rel_tol);
  expect_near("S = H P Hᵀ + R", result.S, S, checks.rel_tol);
  x += K * (model.z - model.h);
  P = I_KH * P * I_KH.transpose() + K * model.R * K.transpose();
  expect_near("estimate after update (x + K (z − h))", strategy.estimate(), x, checks.rel_tol);
  expect_near("covariance after update (Joseph form)", strategy.covariance(), P, checks.rel_tol);

  // Covariance mode: no z, no h; the covariance is updated, the estimate left alone.
  MeasurementModel covariance_model;
  covariance_model.H = model.H;
  covariance_model.R = model.R;
  const Eigen::MatrixXd S2 = model.H * P * model.H.transpose() + model.R;
  const Eigen::MatrixXd K2 = P * model.H.transpose() * S2.inverse();
  strategy.update(covariance_model);
  P = P - K2 * S2 * K2.transpose();
  expect_near("estimate after a covariance-mode update", strategy.estimate(), x, checks.rel_tol);
  expect_near("covariance after a covariance-mode update", strategy.covariance(), P, checks.rel_tol);

  strategy.remove_block("a");
  expect_near("estimate after remove_block", strategy.estimate(), x.tail(nb), checks.rel_tol);
  expect_near("covariance after remove_block (kept block and cross terms)", strategy.covariance(),
              P.bottomRightCorner(nb, nb), checks.rel_tol);
}

}  // namespace

void check_fusion_strategy(FusionStrategy& strategy, const StrategyChecks& checks) {
  SCOPED_TRACE("fusion strategy '" + strategy.label() + "'");
  exercise_strategy(strategy, checks);
  // Each Monte Carlo run filters with a clone of the configured strategy: taken here from one
  // that holds states, it must have none and the same label, and pass the same checks.
  std::unique_ptr<FusionStrategy> copy;
  try {
    copy = strategy.clone();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "clone() threw: " << e.what();
    return;
  }
  SCOPED_TRACE("its clone()");
  EXPECT_EQ(copy->label(), strategy.label()) << "clone() lost the context";
  exercise_strategy(*copy, checks);
}

}  // namespace pntfuse::testing
