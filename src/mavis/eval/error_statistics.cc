#include "mavis/eval/error_statistics.h"

#include <algorithm>
#include <cmath>

namespace mavis::eval {

ErrorStatistics ComputeErrorStatistics(const std::vector<double>& errors) {
  ErrorStatistics stats;
  stats.count = errors.size();
  if (errors.empty()) return stats;
  const double n = static_cast<double>(errors.size());

  double sum = 0.0;
  double sse = 0.0;
  stats.min = errors.front();
  stats.max = errors.front();
  for (const double e : errors) {
    sum += e;
    sse += e * e;
    stats.min = std::min(stats.min, e);
    stats.max = std::max(stats.max, e);
  }
  stats.sse = sse;
  stats.mean = sum / n;
  stats.rmse = std::sqrt(sse / n);
  // Two passes for the variance: sse/n - mean^2 cancels badly when errors are nearly equal.
  double squared_deviations = 0.0;
  for (const double e : errors) squared_deviations += (e - stats.mean) * (e - stats.mean);
  stats.std = std::sqrt(squared_deviations / n);

  std::vector<double> sorted = errors;
  const std::size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(mid), sorted.end());
  stats.median = sorted[mid];
  if (sorted.size() % 2 == 0) {
    const double lower = *std::max_element(sorted.begin(), sorted.begin() + mid);
    stats.median = 0.5 * (lower + stats.median);
  }
  return stats;
}

}  // namespace mavis::eval
