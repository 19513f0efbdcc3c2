#pragma once

// ProgressBar: a one-line terminal progress bar for long simulated runs, redrawn in place with
// '\r':
//
//   [##############----------------]  47%  12.3 / 26.0 s  2.41 sim-s/wall-s  ETA 0:06
//
// The rate is simulated seconds per wall-clock second since the first update (setup before the
// loop does not count), the ETA the remaining simulated time at that rate. It draws only when its
// stream is a terminal (or when forced), so pipes, logs and tests stay clean; it writes to stderr
// (never stdout, which belongs to a command's own output) and at most every min_interval_s.

#include <chrono>
#include <cstdio>
#include <string>

#include "mavis/base/timestamp.h"

namespace mavis::pipelines {

struct ProgressBarOptions {
  bool enabled = true;          // false: never draws
  bool force = false;           // draw even when the stream is not a terminal
  std::FILE* stream = nullptr;  // null: stderr
  int width = 30;               // cells of the bar
  double min_interval_s = 0.1;  // between redraws (the last update always draws)
  std::string label = {};       // printed before the bar when not empty

  void Check() const;
};

// The line without '\r': fraction in [0, 1] (clamped), done/total in seconds, rate in simulated
// seconds per wall second (<= 0: unknown, shown as "-", and so is the ETA).
std::string FormatProgressLine(double done_s, double total_s, double rate, int width,
                               const std::string& label = {});

// "0:07", "12:34", "1:02:03"; negative or non-finite gives "-".
std::string FormatDuration(double seconds);

class ProgressBar {
 public:
  explicit ProgressBar(const ProgressBarOptions& options = {});
  ~ProgressBar();  // Finish()
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Redraws when due. done_ns == total_ns always draws.
  void Update(Timestamp done_ns, Timestamp total_ns);
  // Ends the line (once) if anything was drawn.
  void Finish();

  // True when this bar writes anything (enabled, and a terminal or forced).
  bool active() const { return active_; }

 private:
  using Clock = std::chrono::steady_clock;

  ProgressBarOptions options_;
  std::FILE* stream_ = nullptr;
  bool active_ = false;
  bool drawn_ = false;
  bool finished_ = false;
  bool has_first_ = false;
  Timestamp first_ns_ = 0;  // done_ns of the first update
  Clock::time_point start_;
  Clock::time_point last_draw_;
  std::size_t last_length_ = 0;
};

}  // namespace mavis::pipelines
