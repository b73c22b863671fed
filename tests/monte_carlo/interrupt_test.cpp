// Ctrl-C and kill on the real binary (label e2e). Ctrl-C: workers finish their current run, no
// new run starts, the statistics of the completed runs are written under their final names,
// summary.json says "partial": true, the exit code is 130 (128 + SIGINT). Killed: the previous
// result stays whole. A run after another into the same directory leaves none of its files.
#include "mc_test_util.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// The staging directory of a run into `dir` (OutputTransaction), or empty.
fs::path staging_dir(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir.parent_path()))
    if (entry.path().filename().string().rfind("." + dir.filename().string() + ".pntfuse-staging-", 0) == 0)
      return entry.path();
  return {};
}

// `pntfuse run` of the Monte Carlo figure-eight (60 s) into `dir` with `overrides`; returns the
// exit status (waitpid) after `signal` was sent once the first run's trace is written (0: none).
int run_monte_carlo(const fs::path& dir, std::vector<std::string> overrides, int signal) {
  const std::string config = pntfuse::test::config_file("figure8_doppler_lidar_mc.yaml").string();
  std::vector<std::string> args{PNTFUSE_BINARY, "run", config, "-o", dir.string(), "-j", "2", "-q",
                                "--set", "trajectory.duration=60", "--set", "output.plots=false"};
  for (const std::string& o : overrides) {
    args.push_back("--set");
    args.push_back(o);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  if (signal != 0) {
    // Mid-ensemble: the first run has finished (its trace is written into the staging directory).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      const fs::path staging = staging_dir(dir);
      if (!staging.empty() && fs::exists(staging / "runs" / "run_0000.csv")) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    kill(pid, signal);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) names.insert(fs::relative(entry.path(), dir).string());
  return names;
}

TEST(MonteCarloInterrupt, SigintWritesPartialStatistics) {
  const fs::path dir = pntfuse::test::temp_dir("sigint");
  const int status = run_monte_carlo(dir, {"monte_carlo.runs=100000", "monte_carlo.saved_runs=1"}, SIGINT);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_EQ(slurp(dir / ".pntfuse-output").rfind("pntfuse output directory, partial", 0), 0u);

  const std::string summary = slurp(dir / "summary.json");
  EXPECT_NE(summary.find("\"partial\": true"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"runs_requested\": 100000"), std::string::npos);
  // monte_carlo.csv complete: header + one row per epoch (0..60 s), 1 + 3·15 columns each.
  std::istringstream csv(slurp(dir / "monte_carlo.csv"));
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 45) << "row " << rows;
    ++rows;
  }
  EXPECT_EQ(rows, 62);
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  EXPECT_EQ(staging_dir(dir), fs::path());
  fs::remove_all(dir);
}

TEST(MonteCarloOutputDirectory, AKilledRunLeavesThePreviousResultWhole) {
  const fs::path dir = pntfuse::test::temp_dir("killed");
  ASSERT_EQ(run_monte_carlo(dir, {"monte_carlo.runs=4", "monte_carlo.saved_runs=2"}, 0), 0);
  const std::set<std::string> before = entries(dir);
  const std::string summary = slurp(dir / "summary.json");
  const int status = run_monte_carlo(dir, {"monte_carlo.runs=100000", "monte_carlo.saved_runs=8"}, SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(entries(dir), before);
  EXPECT_EQ(slurp(dir / "summary.json"), summary);
  const fs::path left = staging_dir(dir);  // the killed run's, hidden beside the result
  EXPECT_TRUE(fs::exists(left / "runs" / "run_0000.csv"));
  fs::remove_all(left);
  fs::remove_all(dir);
}

// The reproduction: a covariance run after a Monte Carlo run, and a Monte Carlo run
// saving fewer runs than the one before, into the same directory.
TEST(MonteCarloOutputDirectory, ANewRunLeavesNoFileOfThePreviousOne) {
  const fs::path dir = pntfuse::test::temp_dir("stale");
  ASSERT_EQ(run_monte_carlo(dir, {"monte_carlo.runs=6", "monte_carlo.saved_runs=6"}, 0), 0);
  EXPECT_TRUE(fs::exists(dir / "runs" / "run_0005.csv"));
  ASSERT_EQ(run_monte_carlo(dir, {"monte_carlo.runs=3", "monte_carlo.saved_runs=2"}, 0), 0);
  EXPECT_EQ(entries(dir), (std::set<std::string>{".pntfuse-output", "covariance.csv", "filter_sigma.csv", "monte_carlo.csv",
                                                 "nees.csv", "summary.json", "runs", "runs/run_0000.csv",
                                                 "runs/run_0001.csv"}));
  ASSERT_EQ(run_monte_carlo(dir, {"mode=covariance"}, 0), 0);
  EXPECT_EQ(entries(dir), (std::set<std::string>{".pntfuse-output", "covariance.csv", "summary.json"}));
  EXPECT_NE(slurp(dir / "summary.json").find("\"mode\": \"covariance\""), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
