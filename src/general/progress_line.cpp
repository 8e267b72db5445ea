#include "ancfit/general/progress_line.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace ancfit {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  return text;
}

ProgressLine::ProgressLine(std::string label, long total)
    : label_(std::move(label)), total_(total), start_(Clock::now()), last_(start_), tty_(isatty(STDERR_FILENO) != 0) {}

void ProgressLine::update(long done, long failed) {
  const bool final = done == total_;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() && !final) return;  // someone else is printing
  if (!lock.owns_lock()) lock.lock();
  if (done <= printed_) return;
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (!final && since < (tty_ ? 0.25 : 10.0)) return;
  last_ = now;
  printed_ = done;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = done > 0 ? elapsed * double(total_ - done) / double(done) : NAN;
  std::fprintf(stderr, "%s%s %ld/%ld (%.1f %%), %ld failed, elapsed %s, ETA %s%s", tty_ ? "\r" : "", label_.c_str(),
               done, total_, 100.0 * double(done) / double(total_), failed, format_duration(elapsed).c_str(),
               final ? "0:00" : format_duration(eta).c_str(), tty_ ? (final ? "\033[K\n" : "\033[K") : "\n");
  std::fflush(stderr);
}

}  // namespace ancfit
