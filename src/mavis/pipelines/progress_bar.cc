#include "mavis/pipelines/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::pipelines {

void ProgressBarOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(width, 0);
  MAVIS_CHECK_OPTION_GE(min_interval_s, 0.0);
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "-";
  const auto total = static_cast<long long>(std::llround(seconds));
  const long long h = total / 3600;
  const long long m = (total / 60) % 60;
  const long long s = total % 60;
  if (h > 0) return fmt::format("{}:{:02d}:{:02d}", h, m, s);
  return fmt::format("{}:{:02d}", m, s);
}

std::string FormatProgressLine(double done_s, double total_s, double rate, int width,
                               const std::string& label) {
  const double fraction =
      total_s > 0.0 ? std::clamp(done_s / total_s, 0.0, 1.0) : (done_s >= total_s ? 1.0 : 0.0);
  const int filled = std::clamp(static_cast<int>(fraction * width), 0, width);
  const bool known_rate = rate > 0.0 && std::isfinite(rate);
  // One fmt call rather than std::string operator+ chains: GCC 12 at -O3 reports a false
  // -Wrestrict inside char_traits for the latter.
  return fmt::format("{}{}[{:#<{}}{:-<{}}] {:3d}%  {:.1f} / {:.1f} s  {}  ETA {}", label,
                     label.empty() ? "" : " ", "", filled, "", width - filled,
                     static_cast<int>(fraction * 100.0), done_s, total_s,
                     known_rate ? fmt::format("{:.2f} sim-s/wall-s", rate) : "- sim-s/wall-s",
                     known_rate ? FormatDuration(std::max(0.0, total_s - done_s) / rate) : "-");
}

ProgressBar::ProgressBar(const ProgressBarOptions& options)
    : options_(options), start_(Clock::now()), last_draw_(start_) {
  options_.Check();
  stream_ = options_.stream != nullptr ? options_.stream : stderr;
  active_ = options_.enabled && (options_.force || ::isatty(::fileno(stream_)) == 1);
}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(Timestamp done_ns, Timestamp total_ns) {
  if (!active_ || finished_) return;
  const Clock::time_point now = Clock::now();
  const bool last = done_ns >= total_ns;
  const double since_draw_s = std::chrono::duration<double>(now - last_draw_).count();
  if (drawn_ && !last && since_draw_s < options_.min_interval_s) return;
  // The rate is measured from the first update, so that setup before the loop (scene
  // generation, renderer start) does not inflate the ETA.
  if (!has_first_) {
    has_first_ = true;
    first_ns_ = done_ns;
    start_ = now;
  }
  const double wall_s = std::chrono::duration<double>(now - start_).count();
  const double done_s = ToSeconds(done_ns);
  const double rate = wall_s > 0.0 ? ToSeconds(done_ns - first_ns_) / wall_s : 0.0;
  std::string line =
      FormatProgressLine(done_s, ToSeconds(total_ns), rate, options_.width, options_.label);
  // Pads over the tail of a longer previous line (the ETA can shrink by a character).
  const std::size_t length = line.size();
  if (length < last_length_) line.append(last_length_ - length, ' ');
  last_length_ = length;
  std::fputc('\r', stream_);
  std::fputs(line.c_str(), stream_);
  std::fflush(stream_);
  drawn_ = true;
  last_draw_ = now;
}

void ProgressBar::Finish() {
  if (finished_) return;
  finished_ = true;
  if (drawn_) {
    std::fputc('\n', stream_);
    std::fflush(stream_);
  }
}

}  // namespace mavis::pipelines
