// bench_covariance [SCENARIO.yaml] [--repeats N]
// Times `pntfuse run` of a covariance scenario in-process (truth and map reading, the run,
// covariance.csv and summary.json; plots off), median over repeats: the analysis alone (error
// budget off), the analysis with the error budget, the same analysis at 1/4, 1/2 and 1 of its
// duration and with extra FOGM blocks. Every figure is also given as a ratio to a floor measured
// in the same process: the dense algebra such a run cannot avoid, in fixed-size Eigen arithmetic
// (16 states; per epoch Φ P Φᵀ + Qd and a Joseph-form update per measurement, with fixed-size
// H, R, K and the run's own schedule of measurement sizes and update counts). The analysis, its
// budget and the floor are timed in turn within each repeat, and the ratios are the medians of
// the per-repeat ratios: a shared machine's speed drifts over the seconds a benchmark takes.
#include "../common/bench_machine.hpp"

#include <pntfuse/runtime/modes.hpp>
#include <pntfuse/runtime/plugin_loader.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <Eigen/Core>
#include <Eigen/LU>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <random>
#include <sched.h>
#include <string>
#include <unistd.h>
#include <vector>

using namespace pntfuse;
using Clock = std::chrono::steady_clock;

namespace {

using bench::available_processors;
using bench::cpu_model;
using bench::load_average;
using bench::median;





struct SensorSchedule {
  std::string label, plugin;
  long updates = 0;
};

struct RunStats {
  double median_s = 0;
  double median_cpu_s = 0;  // process CPU time: less sensitive than wall time to a loaded machine
  long epochs = 0;
  int states = 0;
  std::vector<SensorSchedule> sensors;
};

RunStats time_run(const std::filesystem::path& scenario_file, const std::vector<std::string>& overrides,
                  int repeats) {
  RunStats stats;
  std::vector<double> times, cpu_times;
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("pntfuse-bench-" + std::to_string(::getpid()));
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    runtime::Scenario scenario = runtime::load_scenario(scenario_file, overrides);
    runtime::PluginLoader loader(null_logger());
    const runtime::ResolvedScenario resolved = runtime::resolve_scenario(std::move(scenario), loader, null_logger());
    runtime::RunOptions options;
    options.output_dir = out;
    options.progress = false;
    runtime::run_scenario(resolved, options);
    times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    cpu_times.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    if (r == 0) {
      const YAML::Node summary = YAML::LoadFile((out / "summary.json").string());
      stats.epochs = summary["epochs"].as<long>();
      stats.states = static_cast<int>(summary["final_sigma"].size());
      for (const YAML::Node& s : summary["sensors"])
        stats.sensors.push_back({s["label"].as<std::string>(), s["plugin"].as<std::string>(),
                                 s["updates"].as<long>()});
    }
  }
  std::filesystem::remove_all(out);
  stats.median_s = median(times);
  stats.median_cpu_s = median(cpu_times);
  return stats;
}

// ---- Floor probe ---------------------------------------------------------------------------
constexpr int kFloorStates = 16;
using Matrix16 = Eigen::Matrix<double, kFloorStates, kFloorStates>;

template <int M>
struct FloorSensor {
  Eigen::Matrix<double, M, kFloorStates> H;
  Eigen::Matrix<double, M, M> R;
  long updates = 0;  // applied at the first `updates` epochs, as in the run
};

// Joseph form with the optimal gain: K = P Hᵀ S⁻¹, P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ.
template <int M>
void joseph_update(Matrix16& P, const FloorSensor<M>& s) {
  const Eigen::Matrix<double, kFloorStates, M> PHt = P * s.H.transpose();
  const Eigen::Matrix<double, M, M> S = s.H * PHt + s.R;
  const Eigen::Matrix<double, kFloorStates, M> K = PHt * S.inverse();
  const Matrix16 A = Matrix16::Identity() - K * s.H;
  P = A * P * A.transpose() + K * s.R * K.transpose();
}

struct FloorProbe {
  Matrix16 Phi, Qd, P0;
  std::vector<FloorSensor<1>> scalar;
  std::vector<FloorSensor<3>> three_axis;
  std::vector<std::string> skipped;  // sensors whose measurement size the probe does not know
  long epochs = 0;
};

// Measurement sizes of the processors in this tree (docs/sensors): position, NED and body
// velocity are three-axis; altitude and the magnetic anomaly are scalar.
int measurement_size(const std::string& plugin) {
  if (plugin == "position" || plugin == "ned_velocity" || plugin == "body_velocity") return 3;
  if (plugin == "altitude" || plugin == "magnetic_anomaly") return 1;
  return 0;
}

FloorProbe make_floor_probe(const RunStats& run) {
  FloorProbe probe;
  probe.epochs = run.epochs;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g;
  auto random = [&](auto& m, double scale) {
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * g(rng);
  };
  // A slowly varying, stable 16-state model (values do not matter for the operation count, but
  // stay finite and normal over the run).
  Matrix16 F;
  random(F, 1e-3);
  probe.Phi = Matrix16::Identity() + F;
  Matrix16 L;
  random(L, 1e-2);
  probe.Qd = L * L.transpose();
  probe.P0 = Matrix16::Identity();
  for (const SensorSchedule& s : run.sensors) {
    const int m = measurement_size(s.plugin);
    if (m == 3) {
      FloorSensor<3> f;
      random(f.H, 1.0);
      f.R = Eigen::Matrix3d::Identity();
      f.updates = s.updates;
      probe.three_axis.push_back(f);
    } else if (m == 1) {
      FloorSensor<1> f;
      random(f.H, 1.0);
      f.R(0, 0) = 1.0;
      f.updates = s.updates;
      probe.scalar.push_back(f);
    } else {
      probe.skipped.push_back(s.label + " (" + s.plugin + ")");
    }
  }
  return probe;
}

// One pass over the run: seconds (wall) and seconds (CPU).
std::pair<double, double> run_floor_probe(const FloorProbe& probe, double& sink) {
  const auto t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  Matrix16 P = probe.P0;
  for (long k = 0; k < probe.epochs; ++k) {
    if (k > 0) P = probe.Phi * P * probe.Phi.transpose() + probe.Qd;
    for (const FloorSensor<3>& s : probe.three_axis)
      if (k < s.updates) joseph_update(P, s);
    for (const FloorSensor<1>& s : probe.scalar)
      if (k < s.updates) joseph_update(P, s);
  }
  sink += P.trace();
  return {std::chrono::duration<double>(Clock::now() - t0).count(),
          static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC};
}

// Scenario copy with `extra` FOGM blocks appended and paths made absolute (written to /tmp).
std::filesystem::path with_extra_fogm(const std::filesystem::path& scenario_file, int extra) {
  YAML::Node root = YAML::LoadFile(scenario_file.string());
  const std::filesystem::path dir = std::filesystem::absolute(scenario_file).parent_path();
  root["trajectory"]["file"] = (dir / root["trajectory"]["file"].as<std::string>()).lexically_normal().string();
  for (YAML::Node m : root["measurements"])
    if (m["map"]) m["map"] = (dir / m["map"].as<std::string>()).lexically_normal().string();
  for (int k = 0; k < extra; ++k) {
    YAML::Node block;
    block["plugin"] = "fogm";
    block["label"] = "extra_" + std::to_string(k);
    block["sigma"] = 1.0;
    block["tau"] = 100.0 + k;
    root["state_blocks"].push_back(block);
  }
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("pntfuse-bench-" + std::to_string(::getpid()) + "-" + std::to_string(extra) + ".yaml");
  std::ofstream(file) << root;
  return file;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path scenario = std::string(PNTFUSE_CONFIG_DIR) + "/ottawa_magnav_lidar.yaml";
  int repeats = 7;
  bench::parse_scenario_arguments(argc, argv, scenario, repeats);
  std::printf("machine: %s, nproc %ld, load average %s\n", cpu_model().c_str(),
              available_processors(), load_average().c_str());
  std::printf("scenario: %s, plots off, %d repeats, median wall time (process CPU time); ratios: "
              "medians of the ratios within each repeat\n",
              scenario.c_str(), repeats);

  const std::vector<std::string> base{"output.plots=false", "error_budget=false"};
  const std::vector<std::string> with_budget{"output.plots=false", "error_budget=true"};
  // The analysis, the analysis with its budget and the floor are timed in turn within each
  // repeat (a few seconds), so that a change of the machine's speed (its neighbours) moves all
  // three alike; every ratio is the median of the per-repeat ratios.
  RunStats full = time_run(scenario, base, 1);  // warm-up, and the schedule of the floor probe
  RunStats budget = full;
  const FloorProbe probe = make_floor_probe(full);
  std::vector<double> analysis_wall, analysis_cpu, budget_wall, budget_cpu, floor_wall, floor_cpu;
  std::vector<double> analysis_per_floor, analysis_per_floor_cpu, budget_per_floor, budget_per_floor_cpu,
      budget_per_analysis, budget_per_analysis_cpu;
  double sink = 0.0;
  for (int r = 0; r < std::max(5, repeats); ++r) {
    const RunStats a = time_run(scenario, base, 1);
    const RunStats b = time_run(scenario, with_budget, 1);
    const auto [wall, cpu] = run_floor_probe(probe, sink);
    analysis_wall.push_back(a.median_s), analysis_cpu.push_back(a.median_cpu_s);
    budget_wall.push_back(b.median_s), budget_cpu.push_back(b.median_cpu_s);
    floor_wall.push_back(wall), floor_cpu.push_back(cpu);
    analysis_per_floor.push_back(a.median_s / wall), analysis_per_floor_cpu.push_back(a.median_cpu_s / cpu);
    budget_per_floor.push_back(b.median_s / wall), budget_per_floor_cpu.push_back(b.median_cpu_s / cpu);
    budget_per_analysis.push_back(b.median_s / a.median_s);
    budget_per_analysis_cpu.push_back(b.median_cpu_s / a.median_cpu_s);
  }
  full.median_s = median(analysis_wall), full.median_cpu_s = median(analysis_cpu);
  budget.median_s = median(budget_wall), budget.median_cpu_s = median(budget_cpu);
  const double floor_s = median(floor_wall), floor_cpu_s = median(floor_cpu);
  long updates = 0;
  for (const auto& s : probe.three_axis) updates += s.updates;
  for (const auto& s : probe.scalar) updates += s.updates;
  std::printf("floor: fixed-size Eigen, %d states, %ld epochs (Φ P Φᵀ + Qd), %zu three-axis + %zu "
              "scalar sensors (%ld Joseph updates with the run's schedule): %.4f s wall, %.4f s CPU, "
              "%.2f us per epoch (checksum %.3g)\n",
              kFloorStates, probe.epochs, probe.three_axis.size(), probe.scalar.size(), updates, floor_s,
              floor_cpu_s, 1e6 * floor_s / static_cast<double>(probe.epochs), sink);
  if (full.states != kFloorStates)
    std::printf("  note: the scenario has %d states; the floor is the %d-state probe\n", full.states,
                kFloorStates);
  for (const std::string& s : probe.skipped)
    std::printf("  note: %s not in the floor (measurement size unknown to the probe)\n", s.c_str());

  auto report = [&](const char* what, const RunStats& s, const std::vector<double>& per_floor,
                    const std::vector<double>& per_floor_cpu) {
    std::printf("%s: %.3f s wall (%.3f s CPU) = %.2fx the floor (CPU %.2fx), %ld epochs, %d states, "
                "%.1f us per epoch\n",
                what, s.median_s, s.median_cpu_s, median(per_floor), median(per_floor_cpu), s.epochs, s.states,
                1e6 * s.median_s / static_cast<double>(s.epochs));
  };
  report("analysis (error budget off)", full, analysis_per_floor, analysis_per_floor_cpu);
  report("analysis with the error budget", budget, budget_per_floor, budget_per_floor_cpu);
  std::printf("  error budget / analysis = %.2fx wall (%.2fx CPU)\n", median(budget_per_analysis),
              median(budget_per_analysis_cpu));

  std::printf("duration scaling (error budget off, trajectory.duration):\n");
  double t_quarter = 0;
  for (double fraction : {0.25, 0.5, 1.0}) {
    std::vector<std::string> o = base;
    o.push_back("trajectory.duration=" + std::to_string(10800.0 * fraction));
    const RunStats s = time_run(scenario, o, repeats);
    if (fraction == 0.25) t_quarter = s.median_s;
    std::printf("  %5.2fx duration: %.3f s wall, %.3f s CPU = %.2fx the floor (%.2fx the quarter run)\n",
                fraction, s.median_s, s.median_cpu_s, s.median_s / floor_s, s.median_s / t_quarter);
  }
  std::printf("state-count scaling (error budget off, extra FOGM blocks, not observed):\n");
  for (int extra : {0, 4, 8, 16}) {
    const std::filesystem::path file = with_extra_fogm(scenario, extra);
    const RunStats s = time_run(file, base, repeats);
    std::filesystem::remove(file);
    std::printf("  %2d states: %.3f s wall, %.3f s CPU = %.2fx the floor, %.1f us per epoch\n", s.states,
                s.median_s, s.median_cpu_s, s.median_s / floor_s,
                1e6 * s.median_s / static_cast<double>(s.epochs));
  }
  std::printf("load average at the end: %s\n", load_average().c_str());
  return 0;
}
