#include <pntfuse/runtime/progress.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>

namespace pntfuse::runtime {

namespace {

std::atomic<ProgressPolicy> g_policy{ProgressPolicy::when_tty};

constexpr long long kFirstDrawNs = 1'000'000'000;  // nothing for work shorter than a second
constexpr long long kRedrawNs = 200'000'000;       // at most 5 redraws per second (terminal)
constexpr long long kLogLineNs = 10'000'000'000;   // not a terminal: one line per 10 s

std::string clock_text(double seconds) {
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace

void set_progress_policy(ProgressPolicy policy) { g_policy = policy; }
ProgressPolicy progress_policy() { return g_policy; }

Progress::Progress(std::size_t total, std::string label, bool enabled, std::ostream* out)
    : total_(total),
      label_(std::move(label)),
      out_(out ? out : &std::cerr),
      start_(Clock::now()),
      next_draw_ns_(kFirstDrawNs) {
  const ProgressPolicy policy = progress_policy();
  terminal_ = out == nullptr && ::isatty(STDERR_FILENO) == 1;
  active_ = enabled && total_ > 0 &&
            (policy == ProgressPolicy::always || (policy == ProgressPolicy::when_tty && terminal_));
}

Progress::~Progress() { finish(); }

std::string Progress::render(const std::string& label, std::size_t done, std::size_t total,
                             double elapsed_s) {
  const double fraction = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const double rate = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0.0;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %3d%%  %zu/%zu  %.3g/s", label.c_str(),
                static_cast<int>(std::floor(100.0 * fraction)), done, total, rate);
  std::string line = buf;
  if (done >= total)
    line += "  done in " + clock_text(elapsed_s);
  else if (rate > 0)
    line += "  ETA " + clock_text(static_cast<double>(total - done) / rate);
  return line;
}

// A terminal gets one line redrawn in place ('\r', erase to end of line); anything else (a log
// file, a pipe) gets plain lines, no control sequences.
void Progress::draw(std::size_t done) {
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
  if (terminal_)
    *out_ << '\r' << render(label_, done, total_, elapsed_s) << "\x1b[K" << std::flush;
  else
    *out_ << render(label_, done, total_, elapsed_s) << '\n' << std::flush;
  drawn_ = true;
  drawn_done_ = done;
}

void Progress::advance(std::size_t n) {
  const std::size_t done = done_.fetch_add(n) + n;
  if (!active_) return;
  const long long now_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start_).count();
  long long next = next_draw_ns_.load();
  if (now_ns < next ||
      !next_draw_ns_.compare_exchange_strong(next, now_ns + (terminal_ ? kRedrawNs : kLogLineNs)))
    return;
  std::unique_lock<std::mutex> lock(draw_mutex_, std::try_to_lock);
  if (lock && !finished_) draw(std::min(done, total_));
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(draw_mutex_);
  if (finished_) return;
  finished_ = true;
  if (!active_ || !drawn_) return;
  const std::size_t done = std::min(done_.load(), total_);
  if (terminal_) {
    draw(done);
    *out_ << '\n' << std::flush;
  } else if (done != drawn_done_) {
    draw(done);  // the final count, unless the last line already showed it
  }
}

}  // namespace pntfuse::runtime
