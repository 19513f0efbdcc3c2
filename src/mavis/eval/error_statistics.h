#pragma once

// Summary statistics of a list of per-pose errors, defined as evo's PE.get_all_statistics:
// rmse = sqrt(mean(e^2)), mean, median (mean of the two middle values for an even count),
// std = population standard deviation (numpy's default ddof = 0), min, max, sse = sum(e^2).
// Units are those of the errors (m or deg).

#include <cstddef>
#include <vector>

namespace mavis::eval {

struct ErrorStatistics {
  std::size_t count = 0;  // all other fields are 0 when count == 0
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;
  double min = 0.0;
  double max = 0.0;
  double sse = 0.0;
};

ErrorStatistics ComputeErrorStatistics(const std::vector<double>& errors);

}  // namespace mavis::eval
