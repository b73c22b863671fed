#pragma once
// Trade studies (docs/studies.md): a study file names a base scenario, the keys that vary and
// the metrics and requirements of every case; run_study runs the cases (in parallel, resumable)
// and writes study.csv, study.json, search.csv, sensitivity.csv and the cases' own outputs.
#include <pntfuse/config.hpp>
#include <pntfuse/logging.hpp>

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pntfuse::runtime {

// One `vary` entry: a key with its values, or (key empty) a `sensors` pairing.
struct StudyAxis {
  std::string key;                       // --set path, e.g. measurements[gps].sigma
  std::vector<std::string> values;       // YAML text of each value (a pairing's name)
  std::vector<std::vector<std::string>> pairings;  // sensors: the labels each pairing keeps
  bool numeric = false;
  bool log = false;
  bool from_range = false;
  std::string location;                  // "study.yaml:line:col" of the entry
  std::string key_path;                  // "vary[2]"
  std::vector<std::string> value_locations;
  bool is_sensors() const { return key.empty(); }
  std::string column() const { return is_sensors() ? "sensors" : key; }
};

enum class Reducer { at, max, min, rms, mean, first_exceeds };
// Monte Carlo cases: the ensemble std of the estimation error, or the filters' own sigma.
enum class MetricSource { ensemble, filter };

struct StudyMetric {
  std::string name;
  std::string quantity;      // a state column or a derived quantity (derived_quantities.hpp)
  Reducer reducer = Reducer::at;
  double from_s = 0.0;       // window / `at` time, seconds after the truth file's first sample
  std::optional<double> to_s;  // nullopt: the end of the run
  bool at_end = false;
  double threshold = 0.0;    // first_exceeds
  double scale = 1.0;
  MetricSource source = MetricSource::ensemble;
  std::string location;
  std::string key_path;
  std::string spec_text;     // canonical text, part of a case's hash
};

struct StudyRequirement {
  std::size_t metric = 0;    // index into metrics
  std::optional<double> max, min;
};

struct StudySearch {
  std::string key;
  double from = 0.0, to = 0.0;
  double tolerance = 0.01;   // relative when log, else absolute
  bool log = false;
  bool largest = true;       // direction: largest | smallest
  std::string location;
};

struct StudySensitivity {
  std::vector<std::string> keys;
  std::vector<std::string> key_locations;
  double relative_step = 0.05;
  std::string location;
};

struct Study {
  std::filesystem::path file;
  std::string name;
  std::filesystem::path base;            // resolved relative to the study file
  std::string base_location;
  std::vector<std::string> set;          // `set:` overrides of every case, then --set
  std::vector<StudyAxis> vary;
  bool zip = false;
  std::vector<StudyMetric> metrics;
  std::vector<StudyRequirement> requirements;
  std::optional<StudySearch> search;
  std::optional<StudySensitivity> sensitivity;
  std::filesystem::path output_dir;      // output.dir, default out/<name> beside the study file
  std::string output_location, output_key;  // where output.dir (or the name giving out/<name>) is
  std::optional<bool> case_outputs;      // default: on for covariance, off for Monte Carlo
  bool case_plots = false;
  bool plots = true;                     // output.plots: plots/ and study.html of the study
};

// Reads and checks the study file (not the cases). Throws ConfigError (file:line:col: key: ...).
Study load_study(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
// A study file has a top-level `base` key (a scenario never has).
bool is_study_file(const std::filesystem::path& file);

// One case of the grid (or zip): its id, its value index per axis, its overrides.
struct StudyCase {
  std::string id;
  std::vector<std::size_t> value_index;  // per axis
  std::vector<std::string> overrides;    // study.set, then key=value per key axis
  const std::vector<std::string>* sensors = nullptr;  // the pairing's labels, or all
};
std::vector<StudyCase> expand_cases(const Study& study);

struct StudyOptions {
  std::filesystem::path output_dir;      // already resolved (-o or output.dir)
  int jobs = 1;                          // cases in parallel
  bool progress = true;
  const Logger* logger = nullptr;
  const std::atomic<bool>* stop = nullptr;  // SIGINT: no new cases; finished ones kept
};

struct StudySummary {
  std::size_t cases = 0;          // grid cases
  std::size_t evaluations = 0;    // search and sensitivity evaluations besides
  std::size_t ran = 0, reused = 0, failed = 0, not_run = 0;
  bool partial = false;
};

// Loads, resolves and checks every case (grid, search ends, sensitivity steps) against its
// truth before any runs; a bad case is a ConfigError at the study key that made it, naming the
// case. Returns the counts without running anything (pntfuse validate).
StudySummary validate_study(const Study& study, const Logger& logger);

// Validates like validate_study, then runs and writes everything into options.output_dir.
StudySummary run_study(const Study& study, const StudyOptions& options);

}  // namespace pntfuse::runtime
