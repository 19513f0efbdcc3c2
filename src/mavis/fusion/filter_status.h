#pragma once

// What happened to one input of a fusion filter. Expected outcomes (a gated outlier, a
// low-quality velocity, a measurement older than the history) are statuses, never exceptions
// (STYLE.md section 5); the filter state is unchanged unless the status is kAccepted.

#include <string_view>

namespace mavis::fusion {

enum class FilterStatus {
  kAccepted,        // applied to the state
  kCoasting,        // velocity quality below the threshold: not applied, the IMU carries on
  kRejectedByGate,  // Mahalanobis (chi-square) gate failed: an outlier or a floor step
  kOutOfOrder,      // IMU (prediction) input older than the filter state
  kDuplicateTime,   // IMU input with the same time as the filter state (dt = 0)
  kTooOld,          // measurement older than the kept history (max delay)
  kTooFarAhead,     // measurement further ahead of the last IMU input than allowed
  kInvalidInput,    // NaN/inf, non-positive variance or dt, sonar dropout, too much tilt
  kNotInitialised,  // the filter has not been initialised yet
};

constexpr std::string_view ToString(FilterStatus status) {
  switch (status) {
    case FilterStatus::kAccepted:
      return "accepted";
    case FilterStatus::kCoasting:
      return "coasting";
    case FilterStatus::kRejectedByGate:
      return "rejected by gate";
    case FilterStatus::kOutOfOrder:
      return "out of order";
    case FilterStatus::kDuplicateTime:
      return "duplicate time";
    case FilterStatus::kTooOld:
      return "too old";
    case FilterStatus::kTooFarAhead:
      return "too far ahead";
    case FilterStatus::kInvalidInput:
      return "invalid input";
    case FilterStatus::kNotInitialised:
      return "not initialised";
  }
  return "unknown";
}

}  // namespace mavis::fusion
