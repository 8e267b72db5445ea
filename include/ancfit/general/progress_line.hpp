// The progress line of a long loop on stderr (a study's samples, the
// posterior's steps, a design's forward solves): "<label> done/total (pct),
// f failed, elapsed, ETA", overwritten in place on a terminal (every 0.25 s),
// a new line every 10 s otherwise, and always a final line.  Thread-safe:
// workers call update(); a worker that finds the line busy skips its turn.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace ancfit {

// "m:ss", or "h:mm:ss" from an hour; "?" when not finite or negative.
std::string format_duration(double seconds);

class ProgressLine {
 public:
  // label: "samples:" or "design: forward solves", printed as given.
  ProgressLine(std::string label, long total);
  void update(long done, long failed);

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  long total_;
  Clock::time_point start_, last_;
  bool tty_;
  long printed_ = 0;
  std::mutex mutex_;
};

}  // namespace ancfit
