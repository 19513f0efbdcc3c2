#pragma once

// DelayLine: values that become available a fixed number of nanoseconds after they were sent
// (command links, sensor latencies). Exact in int64 time: a value sent at t with delay d is
// released by PopReady(now) for the first now >= t + d, never earlier.

#include <deque>
#include <optional>
#include <utility>

#include "mavis/base/errors.h"
#include "mavis/base/timestamp.h"

namespace mavis::sim {

template <typename T>
class DelayLine {
 public:
  explicit DelayLine(Timestamp delay_ns = 0) : delay_ns_(delay_ns) {
    MAVIS_CHECK(delay_ns >= 0, "negative delay {} ns", delay_ns);
  }

  // Values must be sent in time order (equal times keep their order).
  void Push(Timestamp sent_ns, T value) {
    MAVIS_CHECK(queue_.empty() || sent_ns + delay_ns_ >= queue_.back().first,
                "value sent at {} ns after one sent later", sent_ns);
    queue_.emplace_back(sent_ns + delay_ns_, std::move(value));
  }

  // The most recent value released by now (older released ones are dropped), if any.
  std::optional<T> PopLatest(Timestamp now_ns) {
    std::optional<T> latest;
    while (!queue_.empty() && queue_.front().first <= now_ns) {
      latest = std::move(queue_.front().second);
      queue_.pop_front();
    }
    return latest;
  }

  // The oldest value released by now, if any (for streams where every value counts).
  std::optional<std::pair<Timestamp, T>> PopOldest(Timestamp now_ns) {
    if (queue_.empty() || queue_.front().first > now_ns) return std::nullopt;
    auto front = std::move(queue_.front());
    queue_.pop_front();
    return front;
  }

  Timestamp delay_ns() const { return delay_ns_; }
  bool empty() const { return queue_.empty(); }
  std::size_t size() const { return queue_.size(); }

 private:
  Timestamp delay_ns_ = 0;
  std::deque<std::pair<Timestamp, T>> queue_;  // (release time, value)
};

}  // namespace mavis::sim
