#include <pntfuse/runtime/run_outputs.hpp>

#include <pntfuse/internal/config_node.hpp>
#include <pntfuse/version.hpp>

#include <unistd.h>

#include <atomic>
#include <climits>
#include <cmath>
#include <exception>
#include <map>
#include <thread>

namespace pntfuse::runtime {

void write_sigma_csv(const std::filesystem::path& file, const std::vector<std::string>& state_names,
                     const std::vector<double>& t_s, const Eigen::MatrixXd& sigma) {
  AtomicFile out(file);
  std::vector<std::string> header{kTimeColumn};
  header.insert(header.end(), state_names.begin(), state_names.end());
  CsvWriter csv(out.stream(), header);
  for (std::size_t r = 0; r < t_s.size(); ++r)
    csv.row(t_s[r], sigma.row(static_cast<Eigen::Index>(r)).transpose());
  out.commit();
}

namespace {

std::string file_safe(const std::string& source) {
  std::string s = source;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  return s;
}

}  // namespace

void write_error_budget(const std::filesystem::path& dir, const CovarianceResult& result) {
  const Eigen::Index n = static_cast<Eigen::Index>(result.state_names.size());
  const Eigen::Index epochs = static_cast<Eigen::Index>(result.t_s.size());
  const Eigen::MatrixXd total_variance = result.sigma.array().square().matrix();
  {
    AtomicFile out(dir / kErrorBudgetCsv);
    out.stream() << "source,state,final_variance,final_share,peak_variance,peak_share\n";
    std::vector<Eigen::Index> peak(static_cast<std::size_t>(n));  // per state: the epoch of its largest total variance
    for (Eigen::Index j = 0; j < n; ++j) total_variance.col(j).maxCoeff(&peak[static_cast<std::size_t>(j)]);
    char line[512];
    for (std::size_t s = 0; s < result.budget_sources.size(); ++s) {
      const Eigen::MatrixXd& v = result.budget_variance[s];
      for (Eigen::Index j = 0; j < n; ++j) {
        const Eigen::Index peak_epoch = peak[static_cast<std::size_t>(j)];
        const double final_total = total_variance(epochs - 1, j);
        const double peak_total = total_variance(peak_epoch, j);
        const double final_v = v(epochs - 1, j);
        const double peak_v = v(peak_epoch, j);
        std::snprintf(line, sizeof line, "%s,%s,%.9g,%.6g,%.9g,%.6g\n", result.budget_sources[s].c_str(),
                      result.state_names[static_cast<std::size_t>(j)].c_str(), final_v,
                      final_total > 0 ? final_v / final_total : 0.0, peak_v,
                      peak_total > 0 ? peak_v / peak_total : 0.0);
        out.stream() << line;
      }
    }
    out.commit();
  }
  // One file per source (tens of MB for a 3 h run, mostly number formatting): written by up
  // to two threads, the first failure rethrown.
  const std::size_t sources = result.budget_sources.size();
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(sources);
  const auto write_sources = [&] {
    for (std::size_t s; (s = next++) < sources;) {
      try {
        write_sigma_csv(dir / kErrorBudgetDir / (file_safe(result.budget_sources[s]) + ".csv"), result.state_names,
                        result.t_s, result.budget_variance[s].cwiseMax(0.0).cwiseSqrt());
      } catch (...) {
        errors[s] = std::current_exception();
      }
    }
  };
  std::thread helper(write_sources);
  write_sources();
  helper.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

namespace {

void yaml_to_json(JsonWriter& json, const YAML::Node& node) {
  if (node.IsMap()) {
    json.begin_object();
    for (auto it = node.begin(); it != node.end(); ++it) {
      json.key(it->first.Scalar());
      yaml_to_json(json, it->second);
    }
    json.end_object();
  } else if (node.IsSequence()) {
    json.begin_array();
    for (const auto& element : node) yaml_to_json(json, element);
    json.end_array();
  } else if (node.IsScalar()) {
    double number = 0.0;
    if (YAML::convert<double>::decode(node, number) && node.Tag() != "!") {
      json.value(number);
    } else {
      json.value(node.Scalar());
    }
  } else {
    json.null();
  }
}

void write_vector(JsonWriter& json, const Eigen::Vector3d& v) {
  json.begin_array();
  for (int i = 0; i < 3; ++i) json.value(v(i));
  json.end_array();
}

void write_windows(JsonWriter& json, const std::vector<TimeWindow>& windows) {
  json.begin_array();
  for (const TimeWindow& w : windows) {
    json.begin_object();
    json.field("from", w.from_s).field("to", w.to_s);
    json.end_object();
  }
  json.end_array();
}

std::string host_name() {
  char name[HOST_NAME_MAX + 1] = {};
  return ::gethostname(name, sizeof name - 1) == 0 ? name : "unknown";
}

void write_strings(JsonWriter& json, const std::vector<std::string>& values) {
  json.begin_array();
  for (const std::string& v : values) json.value(v);
  json.end_array();
}

// The scenario's own options as the run used them, defaults included (docs/scenario.md).
void write_options(JsonWriter& json, const Scenario& s) {
  json.begin_object();
  json.field("name", s.name).field("mode", to_string(s.mode));
  json.key("plugin_paths").begin_array();
  for (const auto& dir : s.plugin_paths) json.value(dir.string());
  json.end_array();
  json.key("trajectory").begin_object();
  json.field("file", s.trajectory.file.string());
  json.key("start");
  s.trajectory.start_s ? json.value(*s.trajectory.start_s) : json.null();
  json.key("duration");
  s.trajectory.duration_s ? json.value(*s.trajectory.duration_s) : json.null();
  json.key("columns").begin_object();
  for (const auto& [name, column] : s.trajectory.columns) json.field(name, column);
  json.end_object();
  json.key("smoothing").begin_object();
  json.field("half_window", s.trajectory.smoothing.half_window).field("degree", s.trajectory.smoothing.degree);
  json.end_object();
  json.end_object();
  json.key("propagation").begin_object().field("dt", s.propagation_dt_s).end_object();
  json.key("fusion").begin_object().field("strategy", s.fusion.strategy);
  json.key("feedback").begin_object();
  json.field("enabled", s.fusion.feedback.enabled).field("interval", s.fusion.feedback.interval_s);
  json.end_object().end_object();
  json.key("monte_carlo").begin_object();
  json.field("runs", static_cast<long long>(s.monte_carlo.runs));
  json.field("seed", static_cast<long long>(s.monte_carlo.seed));
  json.field("imu_rate", s.monte_carlo.imu_rate_hz);
  json.field("saved_runs", static_cast<long long>(s.monte_carlo.saved_runs));
  json.field("threads", s.monte_carlo.threads).field("allow_divergence", s.monte_carlo.allow_divergence);
  json.end_object();
  json.key("output").begin_object();
  json.field("dir", s.output.dir.string()).field("plots", s.output.plots).field("plot_format", s.output.plot_format);
  json.end_object();
  json.field("error_budget", s.error_budget);
  json.end_object();
}

// Enough to rerun the result exactly (docs/cli.md "Provenance").
void write_provenance(JsonWriter& json, const Scenario& s, const RunOptions& run) {
  json.key("provenance").begin_object();
  json.field("pntfuse_version", kVersionString).field("git", kGitDescribe);
  json.key("command_line");
  write_strings(json, run.provenance.command_line);
  json.field("working_directory", run.provenance.working_dir.string());
  json.key("set");
  write_strings(json, run.provenance.overrides);
  json.field("start_time_utc", run.provenance.start_time_utc);
  json.field("host", host_name());
  json.field("threads", run.threads).field("hardware_threads", static_cast<long long>(std::thread::hardware_concurrency()));
  json.field("scenario_sha256", sha256_hex_of_file(s.file));
  json.field("trajectory_sha256", sha256_hex_of_file(s.trajectory.file));
  json.key("scenario");  // the document as read, --set applied
  if (s.document) yaml_to_json(json, ConfigNodeAccess::impl(*s.document).node);
  else json.null();
  json.key("options");
  write_options(json, s);
  json.end_object();
}

}  // namespace

SummaryInputs::SummaryInputs(const ResolvedScenario& s, const std::vector<std::string>& names,
                             const std::vector<double>& t_s, const Eigen::MatrixXd& sigma,
                             std::chrono::steady_clock::time_point started)
    : scenario(&s),
      state_names(names),
      final_sigma(sigma.bottomRows(1).transpose()),
      max_sigma(sigma.colwise().maxCoeff().transpose()),
      epochs(static_cast<long>(t_s.size())),
      t_start_s(t_s.front()),
      t_end_s(t_s.back()),
      wall_time_s(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()) {}

void write_summary(const std::filesystem::path& file, const SummaryInputs& in) {
  const ResolvedScenario& resolved = *in.scenario;
  const Scenario& s = resolved.scenario;
  AtomicFile out(file);
  JsonWriter json(out.stream());
  json.begin_object();
  json.field("name", s.name);
  json.field("mode", s.mode == Mode::covariance ? "covariance" : "monte_carlo");
  json.field("scenario_file", s.file.string());
  json.field("trajectory_file", s.trajectory.file.string());
  json.field("t_start", in.t_start_s).field("t_end", in.t_end_s);
  json.field("propagation_dt", s.propagation_dt_s);
  json.field("epochs", static_cast<long long>(in.epochs));
  json.field("wall_time_s", in.wall_time_s);

  json.key("plugins").begin_array();
  std::map<std::filesystem::path, std::string> digests;  // a plugin used twice is read once
  auto plugin = [&](const std::string& label, const LoadedPluginInfo& info) {
    auto digest = digests.find(info.file);
    if (digest == digests.end()) digest = digests.emplace(info.file, sha256_hex_of_file(info.file)).first;
    json.begin_object();
    json.field("label", label).field("plugin", info.name).field("version", info.version);
    json.field("kind", to_string(info.kind)).field("file", info.file.string()).field("sha256", digest->second);
    json.end_object();
  };
  for (std::size_t i = 0; i < s.state_blocks.size(); ++i) plugin(s.state_blocks[i].label, resolved.block_plugins[i]);
  for (std::size_t i = 0; i < s.measurements.size(); ++i) plugin(s.measurements[i].label, resolved.measurement_plugins[i]);
  plugin("fusion", resolved.strategy_plugin);
  json.end_array();

  json.key("sensors").begin_array();
  for (std::size_t i = 0; i < s.measurements.size(); ++i) {
    const MeasurementEntry& m = s.measurements[i];
    json.begin_object();
    json.field("label", m.label).field("plugin", m.plugin).field("interval", m.interval_s);
    json.key("active");
    write_windows(json, m.active);
    json.key("config");
    yaml_to_json(json, ConfigNodeAccess::impl(m.node).node);
    if (i < in.counts.size()) {
      json.field("updates", static_cast<long long>(in.counts[i].applied));
      json.field("skipped", static_cast<long long>(in.counts[i].skipped));
      json.field("rejected", static_cast<long long>(in.counts[i].rejected));
    }
    json.end_object();
  }
  json.end_array();

  json.key("outages").begin_array();
  for (const MeasurementEntry& m : s.measurements) {
    if (m.active.empty()) continue;
    json.begin_object();
    json.field("label", m.label);
    json.key("active");
    write_windows(json, m.active);
    json.end_object();
  }
  json.end_array();

  json.key("state_blocks").begin_array();
  for (std::size_t i = 0; i < s.state_blocks.size(); ++i) {
    json.begin_object();
    json.field("label", s.state_blocks[i].label).field("plugin", s.state_blocks[i].plugin);
    json.key("config");
    yaml_to_json(json, ConfigNodeAccess::impl(s.state_blocks[i].node).node);
    if (const InertialErrorModel* inertial = resolved.state_blocks[i]->inertial()) {
      const ImuErrorModel imu = inertial->imu_model();
      json.key("imu").begin_object();
      json.key("accel_random_walk_sigma"); write_vector(json, imu.accel_random_walk_sigma);
      json.key("gyro_random_walk_sigma"); write_vector(json, imu.gyro_random_walk_sigma);
      json.key("accel_bias_sigma"); write_vector(json, imu.accel_bias_sigma);
      json.key("accel_bias_tau"); write_vector(json, imu.accel_bias_tau_s);
      json.key("gyro_bias_sigma"); write_vector(json, imu.gyro_bias_sigma);
      json.key("gyro_bias_tau"); write_vector(json, imu.gyro_bias_tau_s);
      json.end_object();
    }
    json.end_object();
  }
  json.end_array();

  json.key("updates").begin_object();
  for (std::size_t i = 0; i < s.measurements.size() && i < in.counts.size(); ++i)
    json.field(s.measurements[i].label, static_cast<long long>(in.counts[i].applied));
  json.end_object();
  json.key("skipped").begin_object();
  for (std::size_t i = 0; i < s.measurements.size() && i < in.counts.size(); ++i)
    json.field(s.measurements[i].label, static_cast<long long>(in.counts[i].skipped));
  json.end_object();

  json.key("final_sigma").begin_object();
  for (std::size_t j = 0; j < in.state_names.size(); ++j)
    json.field(in.state_names[j], in.final_sigma(static_cast<Eigen::Index>(j)));
  json.end_object();
  json.key("max_sigma").begin_object();
  for (std::size_t j = 0; j < in.state_names.size(); ++j)
    json.field(in.state_names[j], in.max_sigma(static_cast<Eigen::Index>(j)));
  json.end_object();

  if (in.mode_fields) in.mode_fields(json);
  if (in.run) write_provenance(json, s, *in.run);
  json.end_object();
  out.stream() << "\n";
  out.commit();
}

}  // namespace pntfuse::runtime
