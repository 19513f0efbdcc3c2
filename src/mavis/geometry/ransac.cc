#include "mavis/geometry/ransac.h"

#include <cmath>
#include <limits>

#include "mavis/base/errors.h"

namespace mavis {

void RansacOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(threshold, 0.0);
  MAVIS_CHECK_OPTION_GT(confidence, 0.0);
  MAVIS_CHECK_OPTION_LT(confidence, 1.0);
  MAVIS_CHECK_OPTION_GE(min_iterations, 0);
  MAVIS_CHECK_OPTION_GE(max_iterations, 1);
  MAVIS_CHECK_OPTION_GE(max_iterations, min_iterations);
}

int RansacIterationsNeeded(double inlier_ratio, int sample_size, double confidence) {
  MAVIS_CHECK(sample_size >= 1, "sample size {}", sample_size);
  MAVIS_CHECK(confidence > 0.0 && confidence < 1.0, "confidence {}", confidence);
  constexpr int kMax = std::numeric_limits<int>::max();
  if (!(inlier_ratio > 0.0)) return kMax;
  if (inlier_ratio >= 1.0) return 0;
  const double p_good = std::pow(inlier_ratio, sample_size);
  const double p_fail = 1.0 - p_good;
  if (p_fail <= 1e-15) return 0;
  // log1p keeps precision when an all-inlier sample is very unlikely.
  const double needed = std::log(1.0 - confidence) / std::log1p(-p_good);
  if (!(needed < static_cast<double>(kMax))) return kMax;
  return static_cast<int>(std::ceil(needed));
}

}  // namespace mavis
