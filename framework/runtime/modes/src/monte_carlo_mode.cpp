#include <pntfuse/runtime/monte_carlo_mode.hpp>

#include <pntfuse/runtime/engine.hpp>
#include <pntfuse/runtime/imu_simulation.hpp>
#include <pntfuse/runtime/ins_run.hpp>
#include <pntfuse/runtime/progress.hpp>
#include <pntfuse/runtime/run_outputs.hpp>
#include <pntfuse/runtime/schedule.hpp>
#include <pntfuse/runtime/standard_normal.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace pntfuse::runtime {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double thread_cpu_time_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// F with F Fᵀ = P for a symmetric positive semi-definite P (singular allowed, e.g. zero σ):
// pivoted LDLᵀ, P = Πᵀ L D Lᵀ Π, so F = Πᵀ L D^½.
Eigen::MatrixXd covariance_factor(const Eigen::MatrixXd& P, const std::string& what) {
  const Eigen::Index n = P.rows();
  if (n == 0) return P;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(P);
  const Eigen::VectorXd d = ldlt.vectorD();
  const double scale = std::max(1.0, P.diagonal().cwiseAbs().maxCoeff());
  if (ldlt.info() != Eigen::Success || (d.array() < -1e-12 * scale).any())
    throw std::runtime_error(what + " is not positive semi-definite");
  const Eigen::MatrixXd L = ldlt.matrixL();
  Eigen::MatrixXd F = L * d.cwiseMax(0.0).cwiseSqrt().asDiagonal();
  return ldlt.transpositionsP().transpose() * F;
}

Eigen::VectorXd draw(const Eigen::MatrixXd& factor, Rng& rng, const StandardNormal& normal) {
  Eigen::VectorXd z(factor.cols());
  for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = normal(rng);
  return factor * z;
}

// True when t_s is within 1e-6 IMU intervals of t0_s + k/rate for an integer k >= 0.
bool on_grid(double t_s, double t0_s, double rate_hz) {
  const double k = (t_s - t0_s) * rate_hz;
  return k > -1e-6 && std::abs(k - std::round(k)) <= 1e-6;
}

std::string number(double v) {
  std::ostringstream out;
  out.precision(12);
  out << v;
  return out.str();
}

// x̃ᵀ P⁺ x̃ on the range of P, and its dimension (the NEES and its chi-square dof), computed on
// the correlation matrix C of the states with nonzero variance (scale-free: metres, radians and
// rad/s mix). Full rank (the usual case, process noise on every state): pivoted LDLᵀ. Rank
// deficient (a pivot below 1e-9, e.g. several states driven by one source only): the
// eigen-decomposition, keeping eigenvalues above 1e-9 of the largest, so the NEES is taken
// along the principal directions rather than along arbitrary pivot states.
std::pair<double, int> normalized_error_squared(const Eigen::MatrixXd& P, const Eigen::VectorXd& variance,
                                                const Eigen::VectorXd& error) {
  constexpr double kRankTolerance = 1e-9;
  std::vector<Eigen::Index> idx;
  for (Eigen::Index j = 0; j < variance.size(); ++j)
    if (variance(j) > 0.0) idx.push_back(j);
  const auto k = static_cast<Eigen::Index>(idx.size());
  if (k == 0) return {0.0, 0};
  Eigen::VectorXd s(k), y(k);
  for (Eigen::Index a = 0; a < k; ++a) s(a) = std::sqrt(variance(idx[a]));
  Eigen::MatrixXd C(k, k);
  for (Eigen::Index a = 0; a < k; ++a) {
    y(a) = error(idx[a]) / s(a);
    for (Eigen::Index c = 0; c < k; ++c) C(a, c) = P(idx[a], idx[c]) / (s(a) * s(c));
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(C);
  if (ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() > kRankTolerance) {
    Eigen::VectorXd w = ldlt.transpositionsP() * y;
    ldlt.matrixL().solveInPlace(w);
    return {w.cwiseAbs2().cwiseQuotient(ldlt.vectorD()).sum(), static_cast<int>(k)};
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const Eigen::VectorXd w = eig.eigenvectors().transpose() * y;
  double nees = 0.0;
  int dof = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    if (!(lambda(i) > kRankTolerance * lambda(k - 1))) continue;
    nees += w(i) * w(i) / lambda(i);
    ++dof;
  }
  return {nees, dof};
}

// Everything shared, immutable, by the runs.
struct Shared {
  const ResolvedScenario* scenario = nullptr;
  std::vector<std::shared_ptr<const StateBlock>> blocks;
  std::vector<std::shared_ptr<const MeasurementProcessor>> processors;
  RunSpan span;
  std::vector<TimelineEvent> timeline;
  std::vector<NavSolution> truth_at_event;  // truth at each event time
  std::vector<double> mid_s;                // per event: IMU epoch at mid-interval (linearization)
  std::unique_ptr<IdealImu> imu;
  std::size_t inertial_block = 0;
  std::vector<int> offsets, sizes;
  std::vector<Eigen::MatrixXd> P0_factor;                  // per block
  std::vector<std::vector<std::size_t>> processor_blocks;  // per processor: touched block indices
  Eigen::Index epochs = 0;
  Eigen::Index n = 0;
  std::vector<std::string> state_names;
};

// ConfigErrors for times Monte Carlo cannot put on its IMU grid (the INS is advanced only to
// IMU epochs), naming the key that sets them.
void check_imu_grid(const Scenario& s, const RunSpan& span) {
  const double rate = s.monte_carlo.imu_rate_hz;
  const std::string grid = "a multiple of the IMU interval 1/monte_carlo.imu_rate = " + number(1.0 / rate) + " s";
  auto fail_at = [&](const char* section, const char* key, const std::string& expected) {
    if (s.document && s.document->has(section)) s.document->child(section).fail(key, expected);
    throw ConfigError(s.file.string(), std::string(section) + "." + key, expected);
  };
  if (!on_grid(s.propagation_dt_s, 0.0, rate) || s.propagation_dt_s * rate < 0.5)
    fail_at("propagation", "dt", "expected " + grid + " (monte_carlo mode), got " + number(s.propagation_dt_s));
  if (!on_grid(span.t_end_s, span.t_start_s, rate))
    fail_at("trajectory", "duration",
            "expected a run length that is " + grid + " (monte_carlo mode), got " + number(span.t_end_s - span.t_start_s) +
                " s (from trajectory.start/duration and the truth file's end)");
  for (const MeasurementEntry& m : s.measurements) {
    if (!on_grid(m.interval_s, 0.0, rate) || m.interval_s * rate < 0.5)
      m.node.fail("interval", "expected " + grid + " (monte_carlo mode), got " + number(m.interval_s));
    for (const TimeWindow& w : m.active) {
      const double from_s = span.file_t0_s + w.from_s;
      if (from_s >= span.t_start_s && from_s <= span.t_end_s && !on_grid(from_s, span.t_start_s, rate))
        m.node.fail("active", "expected window starts (from) on the IMU grid, i.e. trajectory.start + " + grid +
                                  " (monte_carlo mode), got from = " + number(w.from_s));
    }
  }
}

Shared prepare(const ResolvedScenario& scenario, const Trajectory& truth) {
  const Scenario& s = scenario.scenario;
  Shared sh;
  sh.scenario = &scenario;
  sh.blocks.assign(scenario.state_blocks.begin(), scenario.state_blocks.end());
  sh.processors.assign(scenario.measurements.begin(), scenario.measurements.end());

  std::vector<std::size_t> inertial;
  for (std::size_t b = 0; b < sh.blocks.size(); ++b)
    if (sh.blocks[b]->inertial()) inertial.push_back(b);
  if (inertial.size() != 1) {
    const std::string expected = "expected exactly one inertial (INS error) state block in monte_carlo mode, e.g. "
                                 "pinson15_ned; found " + std::to_string(inertial.size());
    if (s.document) s.document->fail("state_blocks", expected);
    throw ConfigError(s.file.string(), "state_blocks", expected);
  }
  sh.inertial_block = inertial.front();

  sh.span = run_span(s, truth);
  check_imu_grid(s, sh.span);
  sh.timeline = build_timeline(s, sh.span.file_t0_s, sh.span.t_start_s, sh.span.t_end_s);
  sh.imu = std::make_unique<IdealImu>([&truth](double t) { return truth.at(t); }, sh.span.t_start_s,
                                      sh.span.t_end_s, s.monte_carlo.imu_rate_hz);
  double t = sh.span.t_start_s;
  for (const TimelineEvent& e : sh.timeline) {
    sh.imu->epoch_index(e.t_s);  // every event is on the grid (checked above); throws otherwise
    sh.truth_at_event.push_back(truth.at(e.t_s));
    // Mid-interval IMU epoch (rounded down), as the covariance mode linearizes at mid-interval.
    const std::size_t k0 = sh.imu->epoch_index(t), k1 = sh.imu->epoch_index(e.t_s);
    sh.mid_s.push_back(sh.imu->epoch_time_s(k0 + (k1 - std::min(k1, k0)) / 2));
    sh.epochs += e.epoch ? 1 : 0;
    t = e.t_s;
  }

  for (const auto& block : sh.blocks) {
    sh.offsets.push_back(static_cast<int>(sh.n));
    sh.sizes.push_back(block->num_states());
    sh.n += block->num_states();
    sh.P0_factor.push_back(covariance_factor(block->initial_covariance(), block->label() + ": initial covariance"));
    for (const std::string& name : block->state_names()) sh.state_names.push_back(block->label() + "." + name);
  }
  for (const auto& p : sh.processors) {
    std::vector<std::size_t> touched;
    for (const std::string& label : p->block_labels())
      for (std::size_t b = 0; b < sh.blocks.size(); ++b)
        if (sh.blocks[b]->label() == label) touched.push_back(b);
    sh.processor_blocks.push_back(std::move(touched));
  }
  return sh;
}

// One run's stream from (seed, run) only, so results do not depend on thread scheduling.
Rng run_rng(std::uint64_t seed, long run) {
  const auto r = static_cast<std::uint64_t>(run);
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(r >> 32)};
  return Rng(seq);
}

MonteCarloRunTrace simulate_run(const Shared& sh, long run) {
  const Clock::time_point run_started = Clock::now();
  const double cpu_started_s = thread_cpu_time_s();
  const Scenario& s = sh.scenario->scenario;
  MonteCarloRunTrace trace;
  trace.run = run;
  trace.error.resize(sh.epochs, sh.n);
  trace.variance.resize(sh.epochs, sh.n);
  trace.nees.resize(sh.epochs);
  trace.nees_dof.resize(sh.epochs);
  trace.counts.resize(sh.processors.size());

  Rng rng = run_rng(s.monte_carlo.seed, run);
  const StandardNormal normal;
  FusionEngine engine(sh.blocks, sh.processors, sh.scenario->clone_strategy());
  FusionStrategy& filter = engine.strategy();

  // Initial errors, block order; random-process blocks: their true state.
  const std::size_t nb = sh.blocks.size();
  std::vector<Eigen::VectorXd> x_true(nb);
  for (std::size_t b = 0; b < nb; ++b) x_true[b] = draw(sh.P0_factor[b], rng, normal);

  const InertialErrorModel& model = *sh.blocks[sh.inertial_block]->inertial();
  const int ins_offset = sh.offsets[sh.inertial_block];
  const int ins_size = sh.sizes[sh.inertial_block];
  InsRun ins(*sh.imu, model.imu_model(), rng);
  // The INS starts with zero bias estimates; the true biases are then minus the drawn bias
  // errors (δb = b̂ − b), so the truth is consistent with P0.
  InertialState truth0;
  truth0.nav = sh.truth_at_event.front();
  InertialState est = perturbed_state(model, truth0, x_true[sh.inertial_block]);
  ins.set_true_biases(-est.accel_bias, -est.gyro_bias);
  est.accel_bias.setZero();
  est.gyro_bias.setZero();
  est.nav.t_s = sh.span.t_start_s;
  x_true[sh.inertial_block].setZero();  // the truth has no INS error (what simulate() sees)

  double ins_time_s = 0.0;
  auto advance = [&](double t1_s) {
    const Clock::time_point t0 = Clock::now();
    est = ins.advance(est, t1_s);
    ins_time_s += seconds_since(t0);
  };

  const bool feedback = s.fusion.feedback.enabled;
  const double feedback_interval_s = s.fusion.feedback.interval_s;
  double last_feedback_s = sh.span.t_start_s;
  double t = sh.span.t_start_s;
  Eigen::Index row = 0;
  Eigen::VectorXd touched;
  for (std::size_t e = 0; e < sh.timeline.size(); ++e) {
    const TimelineEvent& event = sh.timeline[e];
    if (event.t_s > t) {
      // Linearized about the INS at the mid-interval IMU epoch (the covariance mode's rule).
      if (sh.mid_s[e] > est.nav.t_s) advance(sh.mid_s[e]);
      const DiscreteDynamics& joint = engine.propagate(est.nav, t, event.t_s);
      for (std::size_t b = 0; b < nb; ++b) {
        if (b == sh.inertial_block) continue;
        const int o = sh.offsets[b], m = sh.sizes[b];
        x_true[b] = joint.Phi.block(o, o, m, m) * x_true[b] +
                    draw(covariance_factor(joint.Qd.block(o, o, m, m), sh.blocks[b]->label() + ": Qd"), rng, normal);
      }
      advance(event.t_s);
      t = event.t_s;
    }
    bool updated = false;
    for (std::size_t i : event.measurements) {
      const std::vector<std::size_t>& blocks = sh.processor_blocks[i];
      int m = 0;
      for (std::size_t b : blocks) m += sh.sizes[b];
      touched.resize(m);
      m = 0;
      for (std::size_t b : blocks) {
        touched.segment(m, sh.sizes[b]) = x_true[b];
        m += sh.sizes[b];
      }
      std::optional<Measurement> z = sh.processors[i]->simulate(sh.truth_at_event[e], touched, rng);
      std::optional<FusionEngine::Update> update;
      if (z) {
        z->t_s = event.t_s;
        update = engine.update(i, *z, est.nav);
      }
      if (!update) {
        ++trace.counts[i].skipped;
        continue;
      }
      ++trace.counts[i].applied;
      updated = true;
    }
    if (feedback && updated &&
        (feedback_interval_s <= 0.0 || event.t_s - last_feedback_s >= feedback_interval_s - 1e-9)) {
      Eigen::VectorXd x = filter.estimate();
      model.correct(est, x.segment(ins_offset, ins_size));
      x.segment(ins_offset, ins_size).setZero();
      filter.set_estimate(x);
      last_feedback_s = event.t_s;
    }
    if (!event.epoch) continue;

    const Eigen::VectorXd& x_hat = filter.estimate();
    const Eigen::MatrixXd& P = filter.covariance();
    const Eigen::VectorXd variance = P.diagonal();
    if (!variance.allFinite() || (variance.array() < -1e-12 * (1.0 + variance.array().abs())).any() ||
        !x_hat.allFinite())
      throw std::runtime_error("run " + std::to_string(run) + ": numerical breakdown at t = " + number(event.t_s) +
                               " s: the filter has non-finite or negative variances");
    Eigen::VectorXd error(sh.n);
    InertialState indicated = est;
    model.correct(indicated, x_hat.segment(ins_offset, ins_size));
    error.segment(ins_offset, ins_size) =
        model.error_state(indicated, ins.truth_state(sh.truth_at_event[e]));
    for (std::size_t b = 0; b < nb; ++b)
      if (b != sh.inertial_block)
        error.segment(sh.offsets[b], sh.sizes[b]) = x_hat.segment(sh.offsets[b], sh.sizes[b]) - x_true[b];
    trace.error.row(row) = error.transpose();
    trace.variance.row(row) = variance.cwiseMax(0.0).transpose();

    const auto [nees, dof] = normalized_error_squared(P, variance, error);
    trace.nees(row) = nees;
    trace.nees_dof(row) = dof;
    ++row;
  }
  trace.ins_time_s = ins_time_s;
  trace.filter_time_s = seconds_since(run_started) - ins_time_s;
  trace.cpu_time_s = thread_cpu_time_s() - cpu_started_s;
  return trace;
}

// Ensemble sums, fed runs in run order (Welford), so the result is independent of threads.
struct Accumulator {
  long count = 0;
  Eigen::MatrixXd mean, m2, variance_sum;
  Eigen::VectorXd nees_sum;
  Eigen::VectorXi nees_dof;
  std::vector<SensorCounts> counts;
  double ins_time_s = 0.0, filter_time_s = 0.0, cpu_time_s = 0.0;

  void add(const MonteCarloRunTrace& r) {
    ++count;
    if (count == 1) {
      mean = r.error;
      m2 = Eigen::MatrixXd::Zero(r.error.rows(), r.error.cols());
      variance_sum = r.variance;
      nees_sum = r.nees;
      nees_dof = r.nees_dof;
      counts = r.counts;
    } else {
      const Eigen::ArrayXXd delta = (r.error - mean).array();
      mean.array() += delta / static_cast<double>(count);
      m2.array() += delta * (r.error - mean).array();
      variance_sum += r.variance;
      nees_sum += r.nees;
      for (std::size_t i = 0; i < counts.size(); ++i) {
        counts[i].applied += r.counts[i].applied;
        counts[i].skipped += r.counts[i].skipped;
      }
    }
    ins_time_s += r.ins_time_s;
    filter_time_s += r.filter_time_s;
    cpu_time_s += r.cpu_time_s;
  }
};

}  // namespace

MonteCarloResult run_monte_carlo(const ResolvedScenario& scenario, const Trajectory& truth,
                                 const MonteCarloSettings& settings) {
  const Shared sh = prepare(scenario, truth);
  const long runs = scenario.scenario.monte_carlo.runs;
  int threads = settings.threads > 0 ? settings.threads
                                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<long>(threads, runs));

  Accumulator acc;
  std::mutex mutex;
  std::map<long, MonteCarloRunTrace> pending;  // finished, waiting for their predecessors
  std::atomic<long> next_run{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  Progress progress(static_cast<std::size_t>(runs), "monte carlo", settings.progress);

  auto worker = [&] {
    for (;;) {
      if (failed.load() || (settings.stop && settings.stop->load())) return;
      const long r = next_run.fetch_add(1);
      if (r >= runs) return;
      try {
        MonteCarloRunTrace trace = simulate_run(sh, r);
        if (settings.on_run) settings.on_run(trace);
        std::lock_guard<std::mutex> lock(mutex);
        pending.emplace(r, std::move(trace));
        while (!pending.empty() && pending.begin()->first == acc.count) {
          acc.add(pending.begin()->second);
          pending.erase(pending.begin());
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed.store(true);
        return;
      }
      progress.advance();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
  progress.finish();
  if (error) std::rethrow_exception(error);

  MonteCarloResult result;
  result.state_names = sh.state_names;
  for (const TimelineEvent& e : sh.timeline)
    if (e.epoch) result.t_s.push_back(e.t_s);
  result.runs_requested = runs;
  result.runs_completed = acc.count;
  result.threads = threads;
  if (acc.count == 0) return result;
  const double N = static_cast<double>(acc.count);
  result.mean = acc.mean;
  result.std = acc.count > 1 ? Eigen::MatrixXd((acc.m2 / (N - 1.0)).cwiseSqrt())
                             : Eigen::MatrixXd::Zero(acc.mean.rows(), acc.mean.cols());
  result.sigma = (acc.variance_sum / N).cwiseSqrt();
  result.nees_mean = acc.nees_sum / N;
  result.nees_dof = acc.nees_dof;
  result.counts = acc.counts;
  result.ins_time_s = acc.ins_time_s;
  result.filter_time_s = acc.filter_time_s;
  result.cpu_time_s = acc.cpu_time_s;
  return result;
}

std::pair<double, double> chi_square_band95(double dof) {
  // Wilson–Hilferty: χ²_p(k) ≈ k (1 − 2/(9k) + z_p √(2/(9k)))³, z_0.975 = 1.959963984540054.
  const double z = 1.959963984540054;
  const double a = 2.0 / (9.0 * dof);
  auto q = [&](double zp) { return dof * std::pow(std::max(0.0, 1.0 - a + zp * std::sqrt(a)), 3); };
  return {q(-z), q(z)};
}

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }

// SIGINT sets g_interrupted while alive; the previous handler is restored afterwards.
class SigintGuard {
 public:
  SigintGuard() {
    g_interrupted.store(false);
    struct sigaction action {};
    action.sa_handler = on_sigint;
    sigemptyset(&action.sa_mask);
    installed_ = sigaction(SIGINT, &action, &previous_) == 0;
  }
  ~SigintGuard() {
    if (installed_) sigaction(SIGINT, &previous_, nullptr);
  }
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;

 private:
  struct sigaction previous_ {};
  bool installed_ = false;
};

void write_monte_carlo_csv(const std::filesystem::path& file, const MonteCarloResult& r) {
  AtomicFile out(file);
  std::vector<std::string> header{"t"};
  for (const std::string& name : r.state_names)
    for (const char* suffix : {".mean", ".std", ".sigma"}) header.push_back(name + suffix);
  CsvWriter csv(out.stream(), header);
  const Eigen::Index n = static_cast<Eigen::Index>(r.state_names.size());
  std::vector<double> row(header.size());
  for (std::size_t e = 0; e < r.t_s.size(); ++e) {
    const auto i = static_cast<Eigen::Index>(e);
    row[0] = r.t_s[e];
    for (Eigen::Index j = 0; j < n; ++j) {
      row[static_cast<std::size_t>(1 + 3 * j)] = r.mean(i, j);
      row[static_cast<std::size_t>(2 + 3 * j)] = r.std(i, j);
      row[static_cast<std::size_t>(3 + 3 * j)] = r.sigma(i, j);
    }
    csv.row(row);
  }
  out.commit();
}

void write_nees_csv(const std::filesystem::path& file, const MonteCarloResult& r) {
  AtomicFile out(file);
  CsvWriter csv(out.stream(), {"t", "nees", "dof", "lower95", "upper95"});
  const double N = static_cast<double>(r.runs_completed);
  for (std::size_t e = 0; e < r.t_s.size(); ++e) {
    const auto i = static_cast<Eigen::Index>(e);
    const double dof = r.nees_dof(i);
    const auto band = dof > 0 ? chi_square_band95(N * dof) : std::pair<double, double>{0.0, 0.0};
    csv.row({r.t_s[e], r.nees_mean(i), dof, band.first / N, band.second / N});
  }
  out.commit();
}

}  // namespace

void run_monte_carlo_mode(const ResolvedScenario& scenario, const Trajectory& truth,
                          const RunOptions& options, Clock::time_point started) {
  const Scenario& s = scenario.scenario;
  const CovarianceResult analysis = run_covariance_analysis(scenario, truth, false);

  const long saved_runs = s.monte_carlo.saved_runs;
  MonteCarloSettings settings;
  settings.threads = options.threads;
  settings.progress = options.progress;
  settings.on_run = [&](const MonteCarloRunTrace& trace) {
    if (trace.run >= saved_runs) return;
    char name[32];
    std::snprintf(name, sizeof name, "run_%04ld.csv", trace.run);
    write_sigma_csv(options.output_dir / "runs" / name, analysis.state_names, analysis.t_s, trace.error);
  };
  MonteCarloResult result;
  {
    SigintGuard guard;
    settings.stop = &g_interrupted;
    result = run_monte_carlo(scenario, truth, settings);
  }
  const bool partial = result.runs_completed < result.runs_requested;
  if (result.runs_completed == 0)
    throw std::runtime_error("monte carlo: interrupted before any run completed; nothing written");
  if (result.t_s != analysis.t_s)
    throw std::logic_error("monte carlo: epochs differ from the covariance analysis");

  write_monte_carlo_csv(options.output_dir / "monte_carlo.csv", result);
  write_sigma_csv(options.output_dir / "covariance.csv", result.state_names, result.t_s, result.sigma);
  write_sigma_csv(options.output_dir / "covariance_analysis.csv", analysis.state_names, analysis.t_s,
                  analysis.sigma);
  write_nees_csv(options.output_dir / "nees.csv", result);

  // Consistency against the covariance analysis, after the first 10 s, where its σ > 0.
  const Eigen::Index n = static_cast<Eigen::Index>(result.state_names.size());
  const auto epochs = static_cast<Eigen::Index>(result.t_s.size());
  const double N = static_cast<double>(result.runs_completed);
  const double settle_s = 10.0;
  Eigen::VectorXd ratio_mean = Eigen::VectorXd::Zero(n), ratio_dev = Eigen::VectorXd::Zero(n),
                  mean_z = Eigen::VectorXd::Zero(n);
  Eigen::VectorXi ratio_epochs = Eigen::VectorXi::Zero(n);
  for (Eigen::Index e = 0; e < epochs; ++e) {
    if (result.t_s[static_cast<std::size_t>(e)] < result.t_s.front() + settle_s) continue;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double sigma = analysis.sigma(e, j);
      if (!(sigma > 0.0)) continue;
      const double ratio = result.std(e, j) / sigma;
      ratio_mean(j) += ratio;
      ratio_dev(j) = std::max(ratio_dev(j), std::abs(ratio - 1.0));
      mean_z(j) = std::max(mean_z(j), std::abs(result.mean(e, j)) / (sigma / std::sqrt(N)));
      ++ratio_epochs(j);
    }
  }
  double nees_sum = 0.0, dof_sum = 0.0;
  long nees_epochs = 0, inside = 0;
  for (Eigen::Index e = 0; e < epochs; ++e) {
    const double dof = result.nees_dof(e);
    if (dof <= 0) continue;
    const auto band = chi_square_band95(N * dof);
    const double v = result.nees_mean(e);
    nees_sum += v;
    dof_sum += dof;
    ++nees_epochs;
    inside += (v >= band.first / N && v <= band.second / N) ? 1 : 0;
  }
  const double mean_dof = nees_epochs > 0 ? dof_sum / static_cast<double>(nees_epochs) : 0.0;
  const auto typical_band = mean_dof > 0 ? chi_square_band95(N * mean_dof) : std::pair<double, double>{0.0, 0.0};

  SummaryInputs summary;
  summary.scenario = &scenario;
  summary.state_names = result.state_names;
  summary.final_sigma = result.sigma.bottomRows(1).transpose();
  summary.max_sigma = result.sigma.colwise().maxCoeff().transpose();
  summary.epochs = static_cast<long>(epochs);
  summary.t_start_s = result.t_s.front();
  summary.t_end_s = result.t_s.back();
  for (const SensorCounts& c : result.counts)  // per run (mean over runs, rounded)
    summary.counts.push_back({std::lround(static_cast<double>(c.applied) / N),
                              std::lround(static_cast<double>(c.skipped) / N)});
  summary.wall_time_s = seconds_since(started);
  summary.mode_fields = [&](JsonWriter& json) {
    json.key("monte_carlo").begin_object();
    json.field("runs_requested", static_cast<long long>(result.runs_requested));
    json.field("runs_completed", static_cast<long long>(result.runs_completed));
    json.field("partial", partial);
    json.field("partial_note", "statistics over runs 0 .. runs_completed-1 (contiguous from run 0)");
    json.field("seed", static_cast<long long>(s.monte_carlo.seed));
    json.field("imu_rate", s.monte_carlo.imu_rate_hz);
    json.field("threads", result.threads);
    json.field("feedback", s.fusion.feedback.enabled);
    json.field("feedback_interval", s.fusion.feedback.interval_s);
    json.key("updates_total").begin_object();
    for (std::size_t i = 0; i < result.counts.size(); ++i)
      json.field(s.measurements[i].label, static_cast<long long>(result.counts[i].applied));
    json.end_object();
    json.key("skipped_total").begin_object();
    for (std::size_t i = 0; i < result.counts.size(); ++i)
      json.field(s.measurements[i].label, static_cast<long long>(result.counts[i].skipped));
    json.end_object();
    json.field("statistics_after_s", settle_s);
    json.key("std_over_covariance_sigma_mean").begin_object();
    for (Eigen::Index j = 0; j < n; ++j)
      if (ratio_epochs(j) > 0) json.field(result.state_names[static_cast<std::size_t>(j)], ratio_mean(j) / ratio_epochs(j));
    json.end_object();
    json.key("std_over_covariance_sigma_max_deviation").begin_object();
    for (Eigen::Index j = 0; j < n; ++j)
      if (ratio_epochs(j) > 0) json.field(result.state_names[static_cast<std::size_t>(j)], ratio_dev(j));
    json.end_object();
    json.key("mean_over_sigma_sqrt_n_max").begin_object();
    for (Eigen::Index j = 0; j < n; ++j)
      if (ratio_epochs(j) > 0) json.field(result.state_names[static_cast<std::size_t>(j)], mean_z(j));
    json.end_object();
    json.key("nees").begin_object();
    json.field("mean", nees_epochs > 0 ? nees_sum / static_cast<double>(nees_epochs) : 0.0);
    json.field("mean_dof", mean_dof);
    json.field("band95_lower", typical_band.first / N);
    json.field("band95_upper", typical_band.second / N);
    json.field("fraction_inside_band95",
               nees_epochs > 0 ? static_cast<double>(inside) / static_cast<double>(nees_epochs) : 0.0);
    json.end_object();
    json.key("time_per_run_s").begin_object();
    json.field("imu_simulation_and_mechanization", result.ins_time_s / N);
    json.field("filter", result.filter_time_s / N);
    json.field("cpu", result.cpu_time_s / N);
    json.field("note", "wall time in the worker thread split at the INS calls; cpu = thread CPU time");
    json.end_object();
    json.end_object();
  };
  write_summary(options.output_dir / "summary.json", summary);
  if (options.logger) {
    if (partial)
      options.logger->warn("monte carlo interrupted: statistics of the first " + std::to_string(result.runs_completed) +
                           " of " + std::to_string(result.runs_requested) + " runs written (summary.json: partial)");
    options.logger->info("monte carlo: " + std::to_string(result.runs_completed) + " runs, " +
                         std::to_string(epochs) + " epochs, " + std::to_string(n) + " states, results in " +
                         options.output_dir.string());
  }
}

}  // namespace pntfuse::runtime
