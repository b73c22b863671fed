#pragma once
// SIGINT while a long command runs: ask it to stop (RunOptions::stop / StudyOptions::stop)
// instead of killing the process.
#include <atomic>
#include <csignal>

namespace pntfuse::cli {

// Exit code of a command stopped by SIGINT (128 + SIGINT, the shell convention), outputs written.
constexpr int kInterrupted = 130;

// While alive, SIGINT sets interrupted(); a second SIGINT kills the process (SA_RESETHAND). The
// previous handler is restored afterwards.
class SigintGuard {
 public:
  SigintGuard();
  ~SigintGuard();
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;
  static const std::atomic<bool>& interrupted();

 private:
  struct sigaction previous_ {};
  bool installed_ = false;
};

}  // namespace pntfuse::cli
