// bench_study [--study FILE] [-j N]: runs the study (default bench/study/ottawa_grid64.yaml)
// into a fresh temporary directory and prints cases/s and the overhead: wall time minus the sum
// of the cases' own run times, over that sum (with -j 1; with -j N over the sum divided by N).
#include <pntfuse/runtime/spdlog_logger.hpp>
#include <pntfuse/runtime/study.hpp>

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  fs::path file = fs::path(PNTFUSE_SOURCE_DIR) / "bench/study/ottawa_grid64.yaml";
  int jobs = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--study") == 0) file = argv[i + 1];
    if (std::strcmp(argv[i], "-j") == 0) jobs = std::stoi(argv[i + 1]);
  }
  pntfuse::runtime::SpdlogLogger logger(pntfuse::runtime::SpdlogLogger::make_stderr_logger(pntfuse::LogLevel::warn));
  const pntfuse::runtime::Study study = pntfuse::runtime::load_study(file);
  pntfuse::runtime::StudyOptions options;
  options.output_dir = fs::temp_directory_path() / ("pntfuse-bench-study-" + std::to_string(::getpid()));
  fs::remove_all(options.output_dir);
  options.jobs = jobs;
  options.progress = false;
  options.logger = &logger;
  const auto started = std::chrono::steady_clock::now();
  const pntfuse::runtime::StudySummary summary = pntfuse::runtime::run_study(study, options);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const YAML::Node json = YAML::LoadFile((options.output_dir / "study.json").string());
  const double setup_s = json["timing"]["setup_s"].as<double>();
  const double cases_s = json["timing"]["case_run_time_sum_s"].as<double>();
  const double ideal_s = cases_s / jobs;
  std::printf("%s: %zu cases, -j %d: wall %.3f s (setup %.3f s), sum of case run times %.3f s\n", file.filename().c_str(),
              summary.cases, jobs, wall_s, setup_s, cases_s);
  std::printf("cases per second %.2f; overhead (wall - sum/j) / (sum/j) = %.1f%%\n", summary.cases / wall_s,
              100.0 * (wall_s - ideal_s) / ideal_s);
  fs::remove_all(options.output_dir);
  return 0;
}
