#include "study_internal.hpp"

#include <pntfuse/internal/config_node.hpp>
#include <pntfuse/runtime/monte_carlo_mode.hpp>
#include <pntfuse/runtime/output.hpp>
#include <pntfuse/runtime/plugin_loader.hpp>
#include <pntfuse/runtime/progress.hpp>
#include <pntfuse/runtime/report.hpp>
#include <pntfuse/runtime/scenario.hpp>
#include <pntfuse/version.hpp>

#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

namespace pntfuse::runtime {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::uint64_t fnv1a(std::uint64_t h, const std::string& text) {
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}
constexpr std::uint64_t kFnvBasis = 1469598103934665603ull;

std::string hex(std::uint64_t h) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

// The message of a ConfigError without its "where: key: " prefix.
std::string message_of(const ConfigError& e) {
  const std::string what = e.what();
  const std::size_t prefix = e.where().size() + (e.key().empty() ? 0 : 2 + e.key().size()) + 2;
  return what.size() > prefix ? what.substr(prefix) : what;
}

std::string csv_cell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}

std::string metric_text(double v) {
  if (std::isinf(v)) return "never";
  if (std::isnan(v)) return "";
  return number_text(v);
}

// One run to make: what a case, a search step or a sensitivity step is.
struct Evaluation {
  std::string id;                      // "007", "search-003-05", "sens-2-plus"
  std::string description;             // "measurements[gps].sigma=3, sensors=lidar"
  std::vector<std::string> overrides;
  const std::vector<std::string>* sensors = nullptr;
  const StudyCase* grid_case = nullptr;  // for error locations
};

struct Prepared {
  Evaluation evaluation;  // what made it (another rank prepares it again from this)
  ResolvedScenario resolved;
  RunPlan plan;
  std::shared_ptr<const Trajectory> truth;
  std::string truth_hash;  // of the truth file's content
  std::string hash;
};

enum class Status { ok, failed, not_run };
const char* to_string(Status s) { return s == Status::ok ? "ok" : s == Status::failed ? "failed" : "not_run"; }

struct Outcome {
  Status status = Status::not_run;
  std::vector<double> metrics;
  std::string error;
  double run_time_s = 0.0;
  bool reused = false;
};

class Runner {
 public:
  bool monte_carlo() const { return monte_carlo_; }

  // The base with every measurement (study.set applied) is resolved first, so that cases of any
  // pairing share its configured instances; when it is not valid alone, the first case is used.
  Runner(const Study& study, const Logger& logger) : study_(study), loader_(logger), base_text_(load_base_text()) {
    try {
      Scenario base = load_scenario_text(base_text_, study_.base, study_.set);
      check_input_files(base);
      reference_ = std::make_unique<ResolvedScenario>(resolve_scenario(std::move(base), loader_, null_logger()));
    } catch (const ConfigError&) {
      reference_.reset();  // the cases' own checks report what is wrong
    }
  }

  // Loads, resolves and plans one evaluation (main thread: plugins load here). Bad input is a
  // ConfigError at the study key that made it, naming the case.
  std::unique_ptr<Prepared> prepare(const Evaluation& e) {
    auto p = std::make_unique<Prepared>();
    p->evaluation = e;
    std::vector<std::string> canonical(study_.vary.size());  // of the varied keys, for error locations
    try {
      Scenario scenario = load_scenario_text(base_text_, study_.base, e.overrides, e.sensors);
      monte_carlo_ = scenario.mode == Mode::monte_carlo;
      for (std::size_t a = 0; a < study_.vary.size(); ++a) {
        try {
          if (!study_.vary[a].is_sensors()) canonical[a] = canonical_key_path(scenario, study_.vary[a].key);
        } catch (const ConfigError&) {
          // the pairing left the entry out: its errors cannot come from this key
        }
      }
      check_input_files(scenario);
      p->resolved = resolve_scenario(std::move(scenario), loader_, null_logger(), reference_.get());
      const TruthSlot& truth = truth_for(p->resolved.scenario);
      p->truth = truth.truth;
      p->truth_hash = truth.content_hash;
      p->plan = plan_run(p->resolved, *p->truth);
    } catch (const ConfigError& error) {
      throw relocate(error, e, canonical);
    }
    for (const StudyMetric& m : study_.metrics) {
      std::string problem = metric_problem(m, p->plan);
      if (problem.empty() && p->resolved.scenario.mode == Mode::covariance && m.source == MetricSource::filter)
        problem = "source: filter is the Monte Carlo filters' own sigma; a covariance case has the covariance only";
      if (problem.empty() && p->resolved.scenario.mode == Mode::monte_carlo &&
          (m.quantity.rfind("along_track", 0) == 0 || m.quantity.rfind("cross_track", 0) == 0))
        problem = "quantity: " + m.quantity + " needs the full N/E covariance, which Monte Carlo cases do not keep";
      if (!problem.empty()) throw ConfigError(m.location, m.key_path, "case " + e.id + " (" + e.description + "): " + problem);
    }
    p->hash = hash(*p);
    if (!reference_) reference_ = std::make_unique<ResolvedScenario>(p->resolved);
    return p;
  }

  // Runs one prepared evaluation (any thread); writes its outputs into `dir` when given.
  Outcome run(const Prepared& p, const std::optional<fs::path>& dir) const {
    Outcome out;
    const Clock::time_point started = Clock::now();
    try {
      const Scenario& s = p.resolved.scenario;
      RunOptions options;
      if (dir) options.output_dir = *dir;
      options.progress = false;
      if (s.mode == Mode::monte_carlo) {
        run_monte_carlo_case(p, dir.has_value(), options, started, out);
      } else {
        // Cases run in parallel (threads, ranks): the budget stays on this case's thread.
        const CovarianceResult result =
            run_covariance_analysis(p.plan, *p.truth, s.error_budget, {}, BudgetThread::caller);
        for (const StudyMetric& m : study_.metrics) out.metrics.push_back(evaluate_metric(m, result, p.plan.span.file_t0_s));
        if (dir) write_covariance_outputs(p.plan, result, options, started);
      }
      if (dir) {
        PlotOptions plots;
        plots.enabled = study_.case_plots;
        plots.format = parse_plot_format(s.output.plot_format);
        plot_run_if_enabled(*dir, plots, null_logger());
      }
      out.status = Status::ok;
    } catch (const std::exception& error) {
      out.status = Status::failed;
      out.metrics.assign(study_.metrics.size(), std::numeric_limits<double>::quiet_NaN());
      out.error = error.what();
    }
    out.run_time_s = seconds_since(started);
    return out;
  }

  // One Monte Carlo case: the ensemble on one thread (cases run in parallel), metrics on the
  // ensemble std or the filters' own sigma; its outputs (with the covariance analysis of the
  // case, as `run` writes them, but no runs/) when asked.
  void run_monte_carlo_case(const Prepared& p, bool write, const RunOptions& options, Clock::time_point started,
                            Outcome& out) const {
    MonteCarloSettings settings;
    settings.threads = 1;
    const MonteCarloResult mc = run_monte_carlo(p.plan, *p.truth, settings);
    if (!mc.diverged.empty() && !p.resolved.scenario.monte_carlo.allow_divergence)
      throw std::runtime_error("monte carlo: " + std::to_string(mc.diverged.size()) + " of " +
                               std::to_string(mc.runs_completed) + " runs diverged (first: run " +
                               std::to_string(mc.diverged.front().run) + ": " + mc.diverged.front().reason + ")");
    CovarianceResult ensemble;  // the quantities' sigma table: no cross terms
    ensemble.state_names = mc.state_names;
    ensemble.t_s = mc.t_s;
    for (const StudyMetric& m : study_.metrics) {
      ensemble.sigma = m.source == MetricSource::filter ? mc.sigma : mc.std;
      out.metrics.push_back(evaluate_metric(m, ensemble, p.plan.span.file_t0_s));
    }
    if (write) write_monte_carlo_outputs(p.plan, run_covariance_analysis(p.plan, *p.truth, false), mc, options, started);
  }


 private:
  std::string load_base_text() {
    try {
      return read_scenario_text(study_.base);
    } catch (const ConfigError& e) {
      throw ConfigError(study_.base_location, "base", message_of(e));
    }
  }

  struct TruthSlot {
    std::shared_ptr<const Trajectory> truth;
    std::string content_hash;
  };

  // Loaded once per distinct `trajectory` (file, smoothing, columns) and shared by the cases.
  const TruthSlot& truth_for(const Scenario& s) {
    std::string key = s.trajectory.file.string() + "|" + std::to_string(s.trajectory.smoothing.half_window) + "|" +
                      std::to_string(s.trajectory.smoothing.degree);
    for (const auto& [name, column] : s.trajectory.columns) key += "|" + name + "=" + column;
    auto& slot = truths_[key];
    if (!slot.truth) {
      slot.truth = std::make_shared<const Trajectory>(
          Trajectory::load_csv(s.trajectory.file, s.trajectory.columns, s.trajectory.smoothing));
      std::ifstream in(s.trajectory.file, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      slot.content_hash = hex(fnv1a(kFnvBasis, text.str()));
    }
    return slot;
  }

  // The case's resolved scenario (document after overrides, plugin versions, truth content) and
  // what the study computes from it.
  std::string hash(const Prepared& p) const {
    YAML::Emitter emitter;
    emitter << ConfigNodeAccess::impl(*p.resolved.scenario.document).node;
    std::uint64_t h = fnv1a(kFnvBasis, emitter.c_str());
    const auto plugin = [&](const LoadedPluginInfo& info) { h = fnv1a(h, info.name + "@" + info.version + "@" + info.file.string()); };
    for (const LoadedPluginInfo& info : p.resolved.block_plugins) plugin(info);
    for (const LoadedPluginInfo& info : p.resolved.measurement_plugins) plugin(info);
    plugin(p.resolved.strategy_plugin);
    h = fnv1a(h, p.truth_hash);
    for (const StudyMetric& m : study_.metrics) h = fnv1a(h, m.spec_text);
    const bool outputs = study_.case_outputs.value_or(p.resolved.scenario.mode == Mode::covariance);
    h = fnv1a(h, std::string(outputs ? "outputs" : "no outputs") + (study_.case_plots ? ", plots" : ""));
    return hex(h);
  }

  // A case's error at the study key that made it: the varied key (a path that does not exist),
  // the value (a value the base rejects), else the base.
  ConfigError relocate(const ConfigError& error, const Evaluation& e, const std::vector<std::string>& canonical) const {
    const std::string what = "case " + e.id + " (" + e.description + "): ";
    const std::string message = message_of(error);
    for (std::size_t a = 0; a < study_.vary.size(); ++a) {
      const StudyAxis& axis = study_.vary[a];
      if (axis.is_sensors()) continue;
      if (error.where() == "--set" && error.key() == axis.key)
        return ConfigError(axis.location, axis.key_path + ".key", axis.key + ": " + message);
      const std::string& key = canonical[a];
      const bool from_axis = !key.empty() && (error.key() == key || error.key().rfind(key + ".", 0) == 0 ||
                                              error.key().rfind(key + "[", 0) == 0);
      if (from_axis && e.grid_case) {
        const std::size_t v = e.grid_case->value_index[a];
        return ConfigError(axis.value_locations[v],
                           axis.key_path + (axis.from_range ? ".range" : ".values[" + std::to_string(v) + "]"),
                           what + error.what());
      }
    }
    if (error.where() == "--set" && study_.search && error.key() == study_.search->key)
      return ConfigError(study_.search->location, "search.key", study_.search->key + ": " + message);
    if (error.where() == "--set") return ConfigError(study_.base_location, "base", what + "--set: " + error.key() + ": " + message);
    return ConfigError(study_.base_location, "base", what + error.what());
  }

  const Study& study_;
  PluginLoader loader_;
  std::string base_text_;
  std::map<std::string, TruthSlot> truths_;
  std::unique_ptr<ResolvedScenario> reference_;  // the first resolution: its instances are shared
  bool monte_carlo_ = false;                     // the cases are Monte Carlo ensembles
};

std::string describe(const Study& study, const StudyCase& c) {
  std::string out;
  for (std::size_t a = 0; a < study.vary.size(); ++a)
    out += (out.empty() ? "" : ", ") + study.vary[a].column() + "=" + study.vary[a].values[c.value_index[a]];
  return out.empty() ? "the base" : out;
}

Evaluation grid_evaluation(const Study& study, const StudyCase& c) {
  return {c.id, describe(study, c), c.overrides, c.sensors, &c};
}

// An evaluation as another rank receives it, and its outcome with the files of its case
// directory (relative path, content) as rank 0 receives them: exact doubles, host byte order.
class Bytes {
 public:
  explicit Bytes(std::string text = {}) : text_(std::move(text)) {}
  template <class T>
  Bytes& put(T v) {
    text_.append(reinterpret_cast<const char*>(&v), sizeof v);
    return *this;
  }
  Bytes& put_text(const std::string& v) {
    put<std::uint64_t>(v.size());
    text_ += v;
    return *this;
  }
  template <class T>
  T get() {
    T v{};
    if (offset_ + sizeof v > text_.size()) throw std::runtime_error("study: truncated message from another rank");
    std::memcpy(&v, text_.data() + offset_, sizeof v);
    offset_ += sizeof v;
    return v;
  }
  std::string get_text() {
    const auto n = static_cast<std::size_t>(get<std::uint64_t>());
    if (offset_ + n > text_.size()) throw std::runtime_error("study: truncated message from another rank");
    offset_ += n;
    return text_.substr(offset_ - n, n);
  }
  std::string& text() { return text_; }

 private:
  std::string text_;
  std::size_t offset_ = 0;
};

std::string describe_job(const Evaluation& e, bool with_dir) {
  Bytes b;
  b.put_text(e.id).put_text(e.description).put<std::uint64_t>(e.overrides.size());
  for (const std::string& o : e.overrides) b.put_text(o);
  b.put<std::uint8_t>(e.sensors ? 1 : 0).put<std::uint64_t>(e.sensors ? e.sensors->size() : 0);
  if (e.sensors)
    for (const std::string& label : *e.sensors) b.put_text(label);
  b.put<std::uint8_t>(with_dir ? 1 : 0);
  return std::move(b.text());
}

std::string encode_outcome(const Outcome& o, const std::optional<fs::path>& dir) {
  Bytes b;
  b.put<std::uint8_t>(static_cast<std::uint8_t>(o.status)).put<std::uint64_t>(o.metrics.size());
  for (double m : o.metrics) b.put(m);
  b.put_text(o.error).put(o.run_time_s);
  std::vector<fs::path> files;
  if (dir && fs::exists(*dir))
    for (const auto& entry : fs::recursive_directory_iterator(*dir))
      if (entry.is_regular_file()) files.push_back(entry.path());
  b.put<std::uint64_t>(files.size());
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream content;
    content << in.rdbuf();
    b.put_text(fs::relative(file, *dir).generic_string()).put_text(content.str());
  }
  return std::move(b.text());
}

// Rank 0: another rank's outcome; its case files written under `dir`.
Outcome decode_outcome(const std::string& bytes, const std::optional<fs::path>& dir) {
  Bytes b(bytes);
  Outcome o;
  o.status = static_cast<Status>(b.get<std::uint8_t>());
  o.metrics.resize(static_cast<std::size_t>(b.get<std::uint64_t>()));
  for (double& m : o.metrics) m = b.get<double>();
  o.error = b.get_text();
  o.run_time_s = b.get<double>();
  const auto files = b.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < files; ++i) {
    const fs::path relative = b.get_text();
    const std::string content = b.get_text();
    if (!dir || relative.is_absolute() || *relative.begin() == "..")
      throw std::runtime_error("study: another rank sent a case file outside its case directory");
    AtomicFile out(*dir / relative);
    out.stream() << content;
    out.commit();
  }
  return o;
}

// Runs `jobs` on `threads` threads (per process: options.transport spreads them over ranks), in
// increasing order; results by index, so the outputs do not depend on the thread or rank count.
// A set stop flag starts no new job. `done(i, outcome)` is called (on some thread) as each job
// finishes.
std::vector<Outcome> run_all(const Runner& runner, const std::vector<const Prepared*>& jobs,
                             const std::vector<std::optional<fs::path>>& dirs, const StudyOptions& options,
                             const std::string& label,
                             const std::function<void(std::size_t, const Outcome&)>& done = nullptr) {
  std::vector<Outcome> outcomes(jobs.size());
  Progress progress(jobs.size(), label, options.progress);
  auto finished = [&](std::size_t i) {
    if (done) done(i, outcomes[i]);
    progress.advance();
  };
  if (options.transport) {
    StudyTransport::Phase phase;
    phase.jobs = jobs.size();
    phase.threads = std::max(1, options.jobs);
    phase.stop = options.stop;
    phase.describe = [&](std::size_t i) { return describe_job(jobs[i]->evaluation, dirs[i].has_value()); };
    phase.run_here = [&](std::size_t i) {
      outcomes[i] = runner.run(*jobs[i], dirs[i]);
      finished(i);
    };
    phase.deliver = [&](std::size_t i, const std::string& bytes) {
      outcomes[i] = decode_outcome(bytes, dirs[i]);
      finished(i);
    };
    options.transport->execute(phase);
    progress.finish();
    return outcomes;
  }
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (;;) {
      if (options.stop && options.stop->load()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      outcomes[i] = runner.run(*jobs[i], dirs[i]);
      finished(i);
    }
  };
  const int threads = std::max(1, std::min<int>(options.jobs, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  progress.finish();
  return outcomes;
}

void write_case_json(const fs::path& file, const Study& study, const std::string& id, const std::string& hash,
                     const Outcome& o) {
  AtomicFile out(file);
  JsonWriter json(out.stream());
  json.begin_object();
  json.field("id", id).field("hash", hash).field("status", to_string(o.status));
  json.field("run_time_s", o.run_time_s);
  if (!o.error.empty()) json.field("error", o.error);
  json.key("metrics").begin_object();
  for (std::size_t m = 0; m < study.metrics.size(); ++m) json.field(study.metrics[m].name, o.metrics[m]);  // never: null
  json.end_object();
  json.end_object();
  out.stream() << "\n";
  out.commit();
}

// The finished outcome recorded in `file` for this hash, if any.
std::optional<Outcome> read_case_json(const fs::path& file, const Study& study, const std::string& hash) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  try {
    const YAML::Node json = YAML::LoadFile(file.string());
    if (json["hash"].as<std::string>() != hash) return std::nullopt;
    Outcome o;
    o.reused = true;
    o.status = json["status"].as<std::string>() == "ok" ? Status::ok : Status::failed;
    o.run_time_s = json["run_time_s"].as<double>();
    if (json["error"]) o.error = json["error"].as<std::string>();
    for (const StudyMetric& m : study.metrics) {
      const YAML::Node v = json["metrics"][m.name];
      const bool never = v.IsNull() && m.reducer == Reducer::first_exceeds && o.status == Status::ok;
      o.metrics.push_back(never ? std::numeric_limits<double>::infinity()
                          : v.IsNull() ? std::numeric_limits<double>::quiet_NaN() : v.as<double>());
    }
    return o;
  } catch (const YAML::Exception&) {
    return std::nullopt;  // unreadable: run the case again
  }
}

bool all_met(const Study& study, const Outcome& o) {
  if (o.status != Status::ok) return false;
  for (const StudyRequirement& r : study.requirements)
    if (!requirement_met(r, o.metrics[r.metric])) return false;
  return true;
}

void write_study_csv(const fs::path& file, const Study& study, const std::vector<StudyCase>& cases,
                     const std::vector<Outcome>& outcomes) {
  AtomicFile out(file);
  std::ostream& csv = out.stream();
  csv << "case";
  for (const StudyAxis& a : study.vary) csv << "," << csv_cell(a.column());
  for (const StudyMetric& m : study.metrics) csv << "," << m.name;
  for (const StudyRequirement& r : study.requirements) csv << ",pass_" << study.metrics[r.metric].name;
  if (!study.requirements.empty()) csv << ",pass";
  csv << ",status,error\n";
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const Outcome& o = outcomes[c];
    csv << cases[c].id;
    for (std::size_t a = 0; a < study.vary.size(); ++a) csv << "," << csv_cell(study.vary[a].values[cases[c].value_index[a]]);
    for (std::size_t m = 0; m < study.metrics.size(); ++m) csv << "," << (o.status == Status::ok ? metric_text(o.metrics[m]) : "");
    for (const StudyRequirement& r : study.requirements)
      csv << "," << (o.status == Status::ok ? (requirement_met(r, o.metrics[r.metric]) ? "pass" : "fail") : "");
    if (!study.requirements.empty()) csv << "," << (o.status == Status::ok ? (all_met(study, o) ? "pass" : "fail") : "");
    csv << "," << to_string(o.status) << "," << csv_cell(o.error) << "\n";
  }
  out.commit();
}

// --- requirement search -------------------------------------------------------------------

struct SearchState {
  std::string status = "searching";  // found | whole_range | none | non_monotone | error
  double pass_value = 0.0, fail_value = 0.0;
  std::vector<double> pass_metrics, fail_metrics;
  int evaluations = 0;
  std::string note;
};

double midpoint(const StudySearch& s, double a, double b) { return s.log ? std::sqrt(a * b) : 0.5 * (a + b); }
bool narrow_enough(const StudySearch& s, double a, double b) {
  return s.log ? std::abs(std::log(b / a)) <= std::log1p(s.tolerance) : std::abs(b - a) <= s.tolerance;
}

// A metric that a requirement bounds must be monotone along the key: its value at the midpoint
// lies between its values at the bracket's ends.
std::string monotonicity_problem(const Study& study, const SearchState& st, const std::vector<double>& mid) {
  for (const StudyRequirement& r : study.requirements) {
    const double a = st.pass_metrics[r.metric], b = st.fail_metrics[r.metric], m = mid[r.metric];
    const double slack = 1e-12 * std::max({std::abs(a), std::abs(b), 1.0});
    if (std::isfinite(a) && std::isfinite(b) && (m < std::min(a, b) - slack || m > std::max(a, b) + slack))
      return study.metrics[r.metric].name + " = " + number_text(m) + " at the midpoint is outside [" +
             number_text(std::min(a, b)) + ", " + number_text(std::max(a, b)) + "] of the bracket's ends";
  }
  return "";
}

// --- sensitivity --------------------------------------------------------------------------

// The value text scaled by `factor`: a number, or every number of a list.
std::string scaled_value(const std::string& text, double factor, const std::string& location, const std::string& key) {
  const YAML::Node node = YAML::Load(text);
  const auto scale = [&](const YAML::Node& scalar) {
    double v = 0.0;
    if (!scalar.IsScalar() || !YAML::convert<double>::decode(scalar, v) || !std::isfinite(v))
      throw ConfigError(location, key, "expected a number or a list of numbers in the base, got " + text);
    return number_text(v * factor);
  };
  if (!node.IsSequence()) return scale(node);
  std::string out = "[";
  for (std::size_t i = 0; i < node.size(); ++i) out += (i ? ", " : "") + scale(node[i]);
  return out + "]";
}

}  // namespace

namespace {

struct StudyWork {
  std::vector<StudyCase> cases;
  std::vector<Evaluation> grid;
  std::vector<std::unique_ptr<Prepared>> prepared;  // parallel to grid
  // search: per combination (grid case, or the base when nothing varies), the two ends
  std::vector<Evaluation> search_ends;
  std::vector<std::unique_ptr<Prepared>> search_prepared;
  // sensitivity: per key, minus and plus
  std::vector<std::string> sens_base, sens_minus, sens_plus;
  std::vector<Evaluation> sens;
  std::vector<std::unique_ptr<Prepared>> sens_prepared;
};

Evaluation with_override(Evaluation e, const std::string& id, const std::string& key, const std::string& value) {
  e.id = id;
  e.description = (e.description == "the base" ? "" : e.description + ", ") + key + "=" + value;
  e.overrides.push_back(key + "=" + value);
  return e;
}

StudyWork prepare_all(Runner& runner, const Study& study) {
  StudyWork w;
  w.cases = expand_cases(study);
  for (const StudyCase& c : w.cases) w.grid.push_back(grid_evaluation(study, c));
  for (const Evaluation& e : w.grid) w.prepared.push_back(runner.prepare(e));
  if (study.search) {
    const StudySearch& s = *study.search;
    for (std::size_t c = 0; c < w.grid.size(); ++c)
      for (const double v : {s.from, s.to}) {
        w.search_ends.push_back(with_override(w.grid[c], "search-" + w.cases[c].id + (v == s.from ? "-lo" : "-hi"),
                                              s.key, number_text(v)));
        w.search_prepared.push_back(runner.prepare(w.search_ends.back()));
      }
  }
  if (study.sensitivity) {
    const StudySensitivity& s = *study.sensitivity;
    const Evaluation base{"base", "the base", study.set, nullptr, nullptr};
    const std::unique_ptr<Prepared> base_run = runner.prepare(base);
    for (std::size_t k = 0; k < s.keys.size(); ++k) {
      const std::string where = s.key_locations[k], key = "sensitivity.keys[" + std::to_string(k) + "]";
      std::string value;
      try {
        value = scenario_value_text(base_run->resolved.scenario, s.keys[k]);
      } catch (const ConfigError& e) {
        throw ConfigError(where, key, s.keys[k] + ": " + message_of(e));
      }
      w.sens_base.push_back(value);
      w.sens_minus.push_back(scaled_value(value, 1.0 - s.relative_step, where, key));
      w.sens_plus.push_back(scaled_value(value, 1.0 + s.relative_step, where, key));
      for (const bool plus : {false, true}) {
        w.sens.push_back(with_override(base, "sens-" + std::to_string(k + 1) + (plus ? "-plus" : "-minus"), s.keys[k],
                                       plus ? w.sens_plus.back() : w.sens_minus.back()));
        w.sens_prepared.push_back(runner.prepare(w.sens.back()));
      }
    }
  }
  return w;
}

std::vector<const Prepared*> pointers(const std::vector<std::unique_ptr<Prepared>>& v) {
  std::vector<const Prepared*> out;
  for (const auto& p : v) out.push_back(p.get());
  return out;
}

}  // namespace

StudySummary validate_study(const Study& study, const Logger& logger) {
  Runner runner(study, logger);
  const StudyWork w = prepare_all(runner, study);
  StudySummary summary;
  summary.cases = w.grid.size();
  summary.evaluations = w.search_ends.size() + w.sens.size();
  return summary;
}

StudySummary run_study(const Study& study, const StudyOptions& options) {
  const Clock::time_point started = Clock::now();
  const Logger& logger = options.logger ? *options.logger : null_logger();
  Runner runner(study, logger);
  StudyWork w = prepare_all(runner, study);
  const double setup_s = seconds_since(started);
  StudySummary summary;
  summary.cases = w.grid.size();
  summary.evaluations = w.search_ends.size() + w.sens.size();
  logger.info("study '" + study.name + "': " + std::to_string(w.grid.size()) + " cases, " +
              std::to_string(summary.evaluations) + " search/sensitivity evaluations, all valid (" +
              number_text(std::round(setup_s * 1000) / 1000) + " s to load and check)");

  // Grid cases: finished ones (same hash) are kept, the others run.
  const bool case_outputs = study.case_outputs.value_or(!runner.monte_carlo());
  std::vector<Outcome> outcomes(w.grid.size());
  std::vector<const Prepared*> jobs;
  std::vector<std::optional<fs::path>> dirs;
  std::vector<std::size_t> job_case;
  for (std::size_t c = 0; c < w.grid.size(); ++c) {
    const fs::path dir = options.output_dir / "cases" / w.cases[c].id;
    if (auto done = read_case_json(dir / "case.json", study, w.prepared[c]->hash)) {
      outcomes[c] = *done;
      continue;
    }
    jobs.push_back(w.prepared[c].get());
    dirs.push_back(case_outputs ? std::optional(dir) : std::nullopt);
    job_case.push_back(c);
  }
  const Clock::time_point cases_started = Clock::now();
  // Each case is recorded as it finishes, so an interrupted study keeps it.
  const std::vector<Outcome> ran = run_all(runner, jobs, dirs, options, "study cases", [&](std::size_t j, const Outcome& o) {
    const std::size_t c = job_case[j];
    write_case_json(options.output_dir / "cases" / w.cases[c].id / "case.json", study, w.cases[c].id,
                    w.prepared[c]->hash, o);
  });
  for (std::size_t j = 0; j < jobs.size(); ++j) outcomes[job_case[j]] = ran[j];
  double case_time_s = 0.0;
  for (const Outcome& o : ran) case_time_s += o.run_time_s;
  const double cases_wall_s = seconds_since(cases_started);
  for (const Outcome& o : outcomes) {
    summary.ran += o.status != Status::not_run && !o.reused;
    summary.reused += o.reused;
    summary.failed += o.status == Status::failed;
    summary.not_run += o.status == Status::not_run;
  }
  summary.partial = summary.not_run > 0;
  write_study_csv(options.output_dir / "study.csv", study, w.cases, outcomes);

  const bool stopped = options.stop && options.stop->load();
  // Requirement search, every combination in lockstep so each step runs in parallel.
  std::vector<SearchState> search(w.grid.size());
  if (study.search && !stopped) {
    const StudySearch& s = *study.search;
    const std::vector<std::optional<fs::path>> no_dirs(w.search_prepared.size());
    const std::vector<Outcome> ends = run_all(runner, pointers(w.search_prepared), no_dirs, options, "search ends");
    for (std::size_t c = 0; c < search.size(); ++c) {
      SearchState& st = search[c];
      const Outcome& lo = ends[2 * c];
      const Outcome& hi = ends[2 * c + 1];
      st.evaluations = 2;
      if (lo.status != Status::ok || hi.status != Status::ok) {
        st.status = "error";
        st.note = lo.status != Status::ok ? lo.error : hi.error;
        continue;
      }
      const Outcome& pass_end = s.largest ? lo : hi;
      const Outcome& fail_end = s.largest ? hi : lo;
      const bool pass_ok = all_met(study, pass_end), fail_ok = all_met(study, fail_end);
      st.pass_value = s.largest ? s.from : s.to;
      st.fail_value = s.largest ? s.to : s.from;
      st.pass_metrics = pass_end.metrics;
      st.fail_metrics = fail_end.metrics;
      if (pass_ok && fail_ok) {
        st.status = "whole_range";
        st.pass_value = st.fail_value;
      } else if (!pass_ok && !fail_ok) {
        st.status = "none";
      } else if (!pass_ok) {
        st.status = "non_monotone";
        st.note = std::string("the requirements fail at the ") + (s.largest ? "low" : "high") + " end but hold at the other";
      }
    }
    for (int step = 0; step < 200; ++step) {
      std::vector<std::size_t> active;
      std::vector<Evaluation> mids;
      std::vector<std::unique_ptr<Prepared>> prepared;
      for (std::size_t c = 0; c < search.size(); ++c) {
        SearchState& st = search[c];
        if (st.status != "searching") continue;
        if (narrow_enough(s, st.pass_value, st.fail_value)) {
          st.status = "found";
          continue;
        }
        active.push_back(c);
        mids.push_back(with_override(w.grid[c], "search-" + w.cases[c].id + "-" + std::to_string(step), s.key,
                                     number_text(midpoint(s, st.pass_value, st.fail_value))));
        prepared.push_back(runner.prepare(mids.back()));
      }
      if (active.empty() || (options.stop && options.stop->load())) break;
      const std::vector<std::optional<fs::path>> mid_dirs(prepared.size());
      StudyOptions quiet = options;
      quiet.progress = false;
      const std::vector<Outcome> results = run_all(runner, pointers(prepared), mid_dirs, quiet, "search");
      for (std::size_t i = 0; i < active.size(); ++i) {
        SearchState& st = search[active[i]];
        const Outcome& o = results[i];
        const double mid = midpoint(s, st.pass_value, st.fail_value);
        ++st.evaluations;
        if (o.status != Status::ok) {
          st.status = "error";
          st.note = o.error;
          continue;
        }
        const std::string problem = monotonicity_problem(study, st, o.metrics);
        if (!problem.empty()) {
          st.status = "non_monotone";
          st.note = problem + " at " + s.key + " = " + number_text(mid);
          continue;
        }
        if (all_met(study, o)) {
          st.pass_value = mid;
          st.pass_metrics = o.metrics;
        } else {
          st.fail_value = mid;
          st.fail_metrics = o.metrics;
        }
      }
    }
    AtomicFile out(options.output_dir / "search.csv");
    std::ostream& csv = out.stream();
    csv << "combination";
    for (const StudyAxis& a : study.vary) csv << "," << csv_cell(a.column());
    csv << "," << csv_cell(s.key) << ",failing_value,status,evaluations,note\n";
    for (std::size_t c = 0; c < search.size(); ++c) {
      const SearchState& st = search[c];
      const bool has_value = st.status == "found" || st.status == "whole_range";
      csv << w.cases[c].id;
      for (std::size_t a = 0; a < study.vary.size(); ++a) csv << "," << csv_cell(study.vary[a].values[w.cases[c].value_index[a]]);
      csv << "," << (has_value ? number_text(st.pass_value) : "") << ","
          << (st.status == "found" ? number_text(st.fail_value) : "") << "," << st.status << "," << st.evaluations << ","
          << csv_cell(st.note) << "\n";
      logger.info("search " + w.cases[c].id + ": " + s.key + " " + (s.largest ? "largest" : "smallest") + " meeting the requirements: " +
                  (has_value ? number_text(st.pass_value) : "-") + " (" + st.status + ")");
    }
    out.commit();
  }

  // Sensitivity: d metric / d ln p by central differences, ranked per metric by magnitude.
  if (study.sensitivity && !(options.stop && options.stop->load())) {
    const StudySensitivity& s = *study.sensitivity;
    const std::vector<std::optional<fs::path>> no_dirs(w.sens_prepared.size());
    const std::vector<Outcome> results = run_all(runner, pointers(w.sens_prepared), no_dirs, options, "sensitivity");
    const double d_ln = std::log1p(s.relative_step) - std::log1p(-s.relative_step);
    AtomicFile out(options.output_dir / "sensitivity.csv");
    std::ostream& csv = out.stream();
    csv << "metric,rank,key,base_value,minus_value,plus_value,metric_minus,metric_plus,d_metric_d_ln_p,error\n";
    for (std::size_t m = 0; m < study.metrics.size(); ++m) {
      std::vector<std::pair<double, std::size_t>> order;
      for (std::size_t k = 0; k < s.keys.size(); ++k) {
        const Outcome& minus = results[2 * k];
        const Outcome& plus = results[2 * k + 1];
        const double d = (plus.metrics[m] - minus.metrics[m]) / d_ln;
        order.emplace_back(d, k);
      }
      std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
        const double x = std::isfinite(a.first) ? std::abs(a.first) : -1.0;
        const double y = std::isfinite(b.first) ? std::abs(b.first) : -1.0;
        return x > y;
      });
      for (std::size_t r = 0; r < order.size(); ++r) {
        const auto [d, k] = order[r];
        const Outcome& minus = results[2 * k];
        const Outcome& plus = results[2 * k + 1];
        const std::string error = minus.status != Status::ok ? minus.error : plus.error;
        csv << study.metrics[m].name << "," << r + 1 << "," << csv_cell(s.keys[k]) << "," << csv_cell(w.sens_base[k]) << ","
            << csv_cell(w.sens_minus[k]) << "," << csv_cell(w.sens_plus[k]) << "," << metric_text(minus.metrics[m]) << ","
            << metric_text(plus.metrics[m]) << "," << (std::isfinite(d) ? number_text(d) : "") << "," << csv_cell(error) << "\n";
      }
    }
    out.commit();
  }
  const bool interrupted = options.stop && options.stop->load();
  summary.partial = summary.partial || interrupted;

  AtomicFile out(options.output_dir / "study.json");
  JsonWriter json(out.stream());
  json.begin_object();
  json.field("name", study.name).field("study_file", study.file.string()).field("base", study.base.string());
  json.field("pntfuse_plugin_api", static_cast<long long>(kPluginApiVersion));
  json.field("combine", study.zip ? "zip" : "grid");
  json.key("set").begin_array();
  for (const std::string& o : study.set) json.value(o);
  json.end_array();
  json.key("vary").begin_array();
  for (const StudyAxis& a : study.vary) {
    json.begin_object().field(a.is_sensors() ? "sensors" : "key", a.column());
    json.field("numeric", a.numeric).field("log", a.log);
    json.key("values").begin_array();
    for (const std::string& v : a.values) json.value(v);
    json.end_array();
    if (a.is_sensors()) {
      json.key("pairings").begin_object();
      for (std::size_t i = 0; i < a.values.size(); ++i) {
        json.key(a.values[i]).begin_array();
        for (const std::string& label : a.pairings[i]) json.value(label);
        json.end_array();
      }
      json.end_object();
    }
    json.end_object();
  }
  json.end_array();
  json.key("metrics").begin_array();
  for (const StudyMetric& m : study.metrics) json.begin_object().field("name", m.name).field("quantity", m.quantity).field("spec", m.spec_text).end_object();
  json.end_array();
  json.key("requirements").begin_array();
  for (const StudyRequirement& r : study.requirements) {
    json.begin_object().field("metric", study.metrics[r.metric].name);
    if (r.max) json.field("max", *r.max);
    if (r.min) json.field("min", *r.min);
    json.end_object();
  }
  json.end_array();
  json.field("cases", w.grid.size()).field("ran", summary.ran).field("reused", summary.reused);
  json.field("failed", summary.failed).field("not_run", summary.not_run).field("partial", summary.partial);
  json.field("search_and_sensitivity_evaluations", summary.evaluations);
  json.field("jobs", options.jobs);
  json.key("timing").begin_object();
  json.field("setup_s", setup_s).field("cases_wall_s", cases_wall_s).field("case_run_time_sum_s", case_time_s);
  json.field("wall_time_s", seconds_since(started));
  json.end_object();
  json.end_object();
  out.stream() << "\n";
  out.commit();
  if (study.plots) plot_study(options.output_dir, PlotOptions{}, logger);
  return summary;
}

void serve_study(const Study& study, const StudyOptions& options) {
  Runner runner(study, options.logger ? *options.logger : null_logger());
  std::mutex preparing;  // prepare() loads plugins: one at a time
  const fs::path scratch = fs::temp_directory_path() / ("pntfuse-study-rank-" + std::to_string(::getpid()));
  StudyTransport::Phase phase;
  phase.threads = std::max(1, options.jobs);
  phase.run_described = [&](const std::string& description) {
    Bytes b(description);
    Evaluation e;
    e.id = b.get_text();
    e.description = b.get_text();
    e.overrides.resize(static_cast<std::size_t>(b.get<std::uint64_t>()));
    for (std::string& o : e.overrides) o = b.get_text();
    const bool has_sensors = b.get<std::uint8_t>() != 0;
    std::vector<std::string> sensors(static_cast<std::size_t>(b.get<std::uint64_t>()));
    for (std::string& label : sensors) label = b.get_text();
    if (has_sensors) e.sensors = &sensors;
    const bool with_dir = b.get<std::uint8_t>() != 0;
    std::unique_ptr<Prepared> prepared;
    {
      std::lock_guard<std::mutex> lock(preparing);
      prepared = runner.prepare(e);
    }
    const std::optional<fs::path> dir = with_dir ? std::optional(scratch / e.id) : std::nullopt;
    const std::string result = encode_outcome(runner.run(*prepared, dir), dir);
    if (dir) fs::remove_all(*dir);
    return result;
  };
  while (options.transport->serve(phase)) {
  }
  std::error_code ignored;
  fs::remove_all(scratch, ignored);
}

}  // namespace pntfuse::runtime
