#pragma once
// Progress indicator on stderr for long work (Monte Carlo runs, long covariance runs):
//   "monte carlo  45%  450/1000  12.3/s  ETA 0:45"
// Drawn only once the work has taken over a second, at most 5 times per second, and only when
// the policy allows (stderr is a TTY, or explicitly enabled; never with -q). On a terminal the
// line is redrawn in place; elsewhere (a log file, a pipe, a given stream) plain lines at most
// every 10 s and a final line, no control characters, never the same final line twice.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <mutex>
#include <string>

namespace pntfuse::runtime {

enum class ProgressPolicy { never, when_tty, always };
// Set once by the CLI (-q: never; PNTFUSE_PROGRESS=1: always; default when_tty).
void set_progress_policy(ProgressPolicy policy);
ProgressPolicy progress_policy();

class Progress {
 public:
  // `enabled` is the caller's own switch (RunOptions::progress); `out` defaults to stderr.
  Progress(std::size_t total, std::string label, bool enabled = true, std::ostream* out = nullptr);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(std::size_t n = 1);  // thread-safe
  void finish();                    // final line (only if anything was drawn); idempotent

  // One status line (no '\r' or newline), e.g. for done=450 of 1000 after 36.6 s.
  static std::string render(const std::string& label, std::size_t done, std::size_t total,
                            double elapsed_s);

 private:
  using Clock = std::chrono::steady_clock;
  void draw(std::size_t done);

  std::size_t total_;
  std::string label_;
  std::ostream* out_;
  bool active_;
  bool terminal_ = false;  // stderr is a TTY (and no stream was given)
  Clock::time_point start_;
  std::atomic<std::size_t> done_{0};
  std::atomic<long long> next_draw_ns_;
  std::mutex draw_mutex_;
  bool drawn_ = false;
  std::size_t drawn_done_ = 0;  // `done` of the last line drawn
  bool finished_ = false;
};

}  // namespace pntfuse::runtime
