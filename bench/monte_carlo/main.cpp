// bench_monte_carlo [SCENARIO.yaml] [--runs N] [--repeats R] [--threads T]
// Times the Monte Carlo simulation of a scenario (default: configs/figure8_doppler_lidar_mc.yaml,
// 1000 runs) in-process: run_monte_carlo with 1 and T threads (median over repeats), the
// covariance analysis of the same scenario, and the per-run cost split into IMU simulation
// (ImuSimulator alone, CPU), mechanization (StrapdownIns alone, CPU) and the filter (the rest of
// a run's CPU time).
// Prints the machine load (the machine may be shared): compare CPU and wall times.
#include "../common/bench_machine.hpp"

#include <pntfuse/runtime/imu_simulation.hpp>
#include <pntfuse/runtime/monte_carlo_mode.hpp>
#include <pntfuse/runtime/plugin_loader.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

using namespace pntfuse;
using namespace pntfuse::runtime;
using Clock = std::chrono::steady_clock;

namespace {

using bench::load_average;
using bench::median;


double cpu_s(clockid_t clock = CLOCK_PROCESS_CPUTIME_ID) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double thread_cpu_s() { return cpu_s(CLOCK_THREAD_CPUTIME_ID); }


struct Timed {
  double wall_s = 0, cpu_s = 0;
  MonteCarloResult result;
};

Timed time_monte_carlo(const ResolvedScenario& s, const Trajectory& truth, int threads, int repeats) {
  std::vector<double> walls, cpus;
  Timed out;
  for (int r = 0; r < repeats; ++r) {
    MonteCarloSettings settings;
    settings.threads = threads;
    const double c0 = cpu_s();
    const auto t0 = Clock::now();
    out.result = run_monte_carlo(s, truth, settings);
    walls.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    cpus.push_back(cpu_s() - c0);
    std::printf("  %d thread(s), repeat %d: %.2f s wall, %.2f s CPU (load %s)\n", threads, r + 1, walls.back(),
                cpus.back(), load_average().c_str());
    std::fflush(stdout);
  }
  out.wall_s = median(walls);
  out.cpu_s = median(cpus);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string file = std::string(PNTFUSE_SOURCE_DIR) + "/configs/figure8_doppler_lidar_mc.yaml";
  long runs = 1000;
  int repeats = 3, threads = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) runs = std::atol(argv[++i]);
    else if (a == "--repeats" && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (a.rfind("--", 0) != 0) file = a;
    else {
      std::fprintf(stderr, "usage: bench_monte_carlo [SCENARIO.yaml] [--runs N] [--repeats R] [--threads T]\n");
      return 2;
    }
  }
  try {
    PluginLoader loader(null_logger());
    const ResolvedScenario s = resolve_scenario(
        load_scenario(file, {"monte_carlo.runs=" + std::to_string(runs), "mode=monte_carlo"}), loader, null_logger());
    const Trajectory truth = Trajectory::load_csv(s.scenario.trajectory.file, s.scenario.trajectory.columns,
                                                 s.scenario.trajectory.smoothing);
    std::printf("scenario %s: %ld runs, imu %g Hz, %u cores, load average at start %s\n", file.c_str(), runs,
                s.scenario.monte_carlo.imu_rate_hz, std::thread::hardware_concurrency(), load_average().c_str());

    // Covariance analysis of the same scenario.
    std::vector<double> cov_walls;
    CovarianceResult cov;
    for (int r = 0; r < std::max(3, repeats); ++r) {
      const auto t0 = Clock::now();
      cov = run_covariance_analysis(s, truth, false);
      cov_walls.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    const double cov_s = median(cov_walls);

    // IMU simulation and mechanization alone, one run's worth, median of 5.
    const RunSpan span = plan_run(s, truth).span;
    const IdealImu imu([&](double t) { return truth.at(t); }, span.t_start_s, span.t_end_s,
                       s.scenario.monte_carlo.imu_rate_hz);
    const StateBlock* ins_block = nullptr;
    for (const auto& b : s.state_blocks)
      if (b->inertial()) ins_block = b.get();
    std::vector<double> sim_t, mech_t;
    double sink = 0;
    for (int r = 0; r < 5; ++r) {
      Rng rng(static_cast<std::uint64_t>(r));
      ImuSimulator sim(ins_block->inertial()->imu_model(), imu.interval_s(), rng);
      std::vector<ImuIncrement> measured(imu.num_intervals());
      double t0 = thread_cpu_s();
      for (std::size_t k = 0; k < imu.num_intervals(); ++k) measured[k] = sim.measure(imu[k], rng);
      sim_t.push_back(thread_cpu_s() - t0);
      InertialState start;
      start.nav = truth.at(span.t_start_s);
      StrapdownIns ins(start);
      t0 = thread_cpu_s();
      for (std::size_t k = 0; k < imu.num_intervals(); ++k) ins.step(measured[k], imu.interval_s());
      mech_t.push_back(thread_cpu_s() - t0);
      sink += ins.state().nav.alt_m;
    }
    const double sim_s = median(sim_t), mech_s = median(mech_t);

    const Timed one = time_monte_carlo(s, truth, 1, repeats);
    const Timed many = time_monte_carlo(s, truth, threads, repeats);
    const double n = static_cast<double>(runs);
    // CPU per run (the machine may be shared, wall times include waiting for a core).
    const double cpu_per_run = one.result.cpu_time_s / n;
    std::printf("\nresults (median over %d repeats; load average now %s)\n", repeats, load_average().c_str());
    std::printf("  Monte Carlo, 1 thread:  %8.2f s wall, %8.2f s CPU\n", one.wall_s, one.cpu_s);
    std::printf("  Monte Carlo, %d threads: %8.2f s wall, %8.2f s CPU\n", threads, many.wall_s, many.cpu_s);
    // On a shared machine the wall-time speed-up is bounded by the CPU share the process gets:
    // CPU/wall is the number of cores it actually used.
    std::printf("  speed-up %d threads / 1 thread: %.2fx wall (cores used: %.2f vs %.2f)\n", threads,
                one.wall_s / many.wall_s, one.cpu_s / one.wall_s, many.cpu_s / many.wall_s);
    std::printf("  per run, CPU: %.2f ms total = IMU simulation %.2f ms + mechanization %.2f ms + filter and "
                "the rest %.2f ms\n", 1e3 * cpu_per_run, 1e3 * sim_s, 1e3 * mech_s, 1e3 * (cpu_per_run - sim_s - mech_s));
    // Strapdown floor: what a run cannot avoid per IMU step, one simulated sample and one
    // mechanization step (fixed-size 3-vector / 3x3 arithmetic), timed alone above.
    const double steps = static_cast<double>(imu.num_intervals());
    const double floor_ns = 1e9 * (sim_s + mech_s) / steps;
    const double step_ns = 1e9 * cpu_per_run / steps;
    std::printf("  per IMU step per core: %.0f ns (everything: IMU, INS, filter at %g Hz updates); strapdown floor "
                "(one IMU sample + one mechanization step) %.0f ns; ratio %.2f\n",
                step_ns, 1.0 / s.scenario.propagation_dt_s, floor_ns, step_ns / floor_ns);
    std::printf("  per run, wall in the workers (1 thread): INS %.2f ms, filter %.2f ms\n",
                1e3 * one.result.ins_time_s / n, 1e3 * one.result.filter_time_s / n);
    std::printf("  covariance analysis: %.4f s wall; one Monte Carlo run (CPU) / covariance run = %.1f; "
                "%ld-run Monte Carlo (%d threads, wall) / covariance = %.0f\n",
                cov_s, cpu_per_run / cov_s, runs, threads, many.wall_s / cov_s);
    std::printf("  bit-identical 1 vs %d threads: %s\n", threads,
                (one.result.mean == many.result.mean && one.result.std == many.result.std &&
                 one.result.sigma == many.result.sigma) ? "yes" : "NO");
    if (sink == 12345.678) std::printf(" ");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
