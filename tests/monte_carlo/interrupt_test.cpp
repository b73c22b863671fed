// Ctrl-C on the real binary (label e2e): workers finish their current run, no new run starts,
// the statistics of the completed runs are written under their final names, summary.json says
// "partial": true, the exit code is 130 (128 + SIGINT).
#include "mc_test_util.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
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

TEST(MonteCarloInterrupt, SigintWritesPartialStatistics) {
  const fs::path dir = pntfuse::test::temp_dir("sigint");
  const std::string config = pntfuse::test::config_file("figure8_doppler_lidar_mc.yaml").string();
  std::vector<std::string> args{PNTFUSE_BINARY, "run", config, "-o", dir.string(), "-j", "2", "-q",
                                "--set", "monte_carlo.runs=100000", "--set", "trajectory.duration=60",
                                "--set", "output.plots=false", "--set", "monte_carlo.saved_runs=1"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  // Interrupt once the first run has finished (its trace is written), i.e. mid-ensemble.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir / "runs" / "run_0000.csv") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 130);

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
  fs::remove_all(dir);
}

}  // namespace
