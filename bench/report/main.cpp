// bench_report [SCENARIO.yaml] [--repeats N]   (N >= 5, default 7)
// Speed of the figures and the HTML report against the analysis they draw. Each repeat runs
// the scenario in-process (default: the shipped configs/ottawa_magnav_lidar.yaml, covariance
// mode, its error budget on, plots off: `output.plots=false`), then times plot_run on its
// output directory with the default PlotOptions (what `pntfuse run` draws). Prints the median
// wall and CPU times, plots / analysis (with the budget as configured, and alone: budget off,
// issue 10's reference), and the machine
// (cores, load average), which matters: the wall times are for a shared machine.
#include "../common/bench_machine.hpp"

#include <pntfuse/runtime/modes.hpp>
#include <pntfuse/runtime/plugin_loader.hpp>
#include <pntfuse/runtime/report.hpp>
#include <pntfuse/runtime/scenario.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

using namespace pntfuse;
using Clock = std::chrono::steady_clock;

namespace {

using bench::cpu_model;
using bench::load_average;
using bench::median;


double seconds(const timeval& tv) {
  return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec);
}

// CPU time (user + system) of this process and of its waited-for children.
double cpu_seconds() {
  rusage self{}, children{};
  ::getrusage(RUSAGE_SELF, &self);
  ::getrusage(RUSAGE_CHILDREN, &children);
  return seconds(self.ru_utime) + seconds(self.ru_stime) + seconds(children.ru_utime) +
         seconds(children.ru_stime);
}

struct Timed {
  double wall_s, cpu_s;
};

template <class F>
Timed timed(F&& f) {
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  f();
  return {std::chrono::duration<double>(Clock::now() - t0).count(), cpu_seconds() - c0};
}



}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path scenario_file =
      std::string(PNTFUSE_CONFIG_DIR) + "/ottawa_magnav_lidar.yaml";
  int repeats = 7;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(5, std::atoi(argv[++i]));  // a median of at least 5
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: bench_report [SCENARIO.yaml] [--repeats N]   (N >= 5, default 7)\n");
      return 0;
    } else {
      scenario_file = a;
    }
  }
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("pntfuse-bench-report-" + std::to_string(::getpid()));
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::printf("machine: %s, nproc %ld (hardware_concurrency %u), load average at start %s\n",
              cpu_model().c_str(), ::sysconf(_SC_NPROCESSORS_ONLN), cores,
              load_average().c_str());
  std::printf("scenario: %s (error budget as configured, output.plots=false), %d repeats, "
              "medians\n", scenario_file.c_str(), repeats);

  const auto analysis = [&](const std::vector<std::string>& overrides) {
    return timed([&] {
      runtime::Scenario scenario = runtime::load_scenario(scenario_file, overrides);
      runtime::PluginLoader loader(null_logger());
      const runtime::ResolvedScenario resolved =
          runtime::resolve_scenario(std::move(scenario), loader, null_logger());
      runtime::RunOptions options;
      options.output_dir = out;
      options.progress = false;
      runtime::run_scenario(resolved, options);
    });
  };
  std::vector<double> run_wall, run_cpu, plot_wall, plot_cpu, total_wall, alone_wall, alone_cpu;
  std::size_t figures = 0;
  for (int r = 0; r < repeats; ++r) {
    // The analysis alone (no error budget) first: what the plots target is measured by.
    const Timed alone = analysis({"output.plots=false", "error_budget=false"});
    alone_wall.push_back(alone.wall_s);
    alone_cpu.push_back(alone.cpu_s);
    const Timed run = analysis({"output.plots=false"});
    const Timed plot = timed([&] {
      const runtime::PlotResult result = runtime::plot_run(out, runtime::PlotOptions{});
      figures = result.figures.size();
    });
    run_wall.push_back(run.wall_s);
    run_cpu.push_back(run.cpu_s);
    plot_wall.push_back(plot.wall_s);
    plot_cpu.push_back(plot.cpu_s);
    total_wall.push_back(run.wall_s + plot.wall_s);
    std::printf("  repeat %d: analysis %.3f s (%.3f s CPU), plots %.3f s (%.3f s CPU)\n", r + 1,
                run.wall_s, run.cpu_s, plot.wall_s, plot.cpu_s);
  }
  std::error_code ec;
  std::filesystem::remove_all(out, ec);

  const double a = median(run_wall), p = median(plot_wall);
  std::printf("analysis (error budget on, plots off): %.3f s wall, %.3f s CPU\n", a,
              median(run_cpu));
  std::printf("plots + report.html (%zu figures, plot_run): %.3f s wall, %.3f s CPU "
              "\n", figures, p, median(plot_cpu));
  std::printf("plots / analysis: %.2f (wall), %.2f (CPU); analysis + plots: %.3f s wall\n",
              p / a, median(plot_cpu) / median(run_cpu), median(total_wall));
  std::printf("analysis alone (error budget off, plots off): %.3f s wall, %.3f s CPU; plots / "
              "analysis alone: %.2f (wall), %.2f (CPU)\n",
              median(alone_wall), median(alone_cpu), p / median(alone_wall), median(plot_cpu) / median(alone_cpu));
  std::printf("load average at end: %s\n", load_average().c_str());
  return 0;
}
