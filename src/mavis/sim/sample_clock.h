#pragma once

// SampleClock: the sample times of a sensor running at a fixed rate, t_k = start + round(k / rate)
// in int64 nanoseconds, so a 200 Hz IMU ticks exactly every 5 ms and no rounding accumulates
// over hours of simulated time.

#include <cmath>
#include <cstdint>

#include "mavis/base/errors.h"
#include "mavis/base/timestamp.h"

namespace mavis::sim {

class SampleClock {
 public:
  SampleClock(double rate_hz, Timestamp start_ns) : rate_hz_(rate_hz), start_ns_(start_ns) {
    MAVIS_CHECK(rate_hz > 0.0, "sample rate {} Hz", rate_hz);
  }

  Timestamp next_ns() const { return TimeOf(index_); }
  void Advance() { ++index_; }
  // Moves to the first sample at or after t_ns.
  void SkipTo(Timestamp t_ns) {
    while (TimeOf(index_) < t_ns) ++index_;
  }
  std::int64_t index() const { return index_; }
  double rate_hz() const { return rate_hz_; }
  Timestamp TimeOf(std::int64_t k) const {
    return start_ns_ + std::llround(static_cast<double>(k) * 1e9 / rate_hz_);
  }

 private:
  double rate_hz_ = 1.0;
  Timestamp start_ns_ = 0;
  std::int64_t index_ = 0;
};

}  // namespace mavis::sim
