#include "mavis/fusion/scale_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::fusion {

void ScaleEstimatorOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(sigma_slam, 0.0);
  MAVIS_CHECK_OPTION_GT(sigma_metric, 0.0);
  MAVIS_CHECK_OPTION_GE(min_metric_m, 0.0);
  MAVIS_CHECK_OPTION_GE(min_pairs, 1);
  MAVIS_CHECK_OPTION_GT(outlier_low, 0.0);
  MAVIS_CHECK_OPTION_LT(outlier_low, 1.0);
  MAVIS_CHECK_OPTION_GT(outlier_high, 1.0);
  MAVIS_CHECK_OPTION_GT(initial_scale, 0.0);
  MAVIS_CHECK_OPTION_LT(sigma_slam, std::numeric_limits<double>::infinity());
  MAVIS_CHECK_OPTION_LT(sigma_metric, std::numeric_limits<double>::infinity());
}

ScaleEstimator::ScaleEstimator(const ScaleEstimatorOptions& options) : options_(options) {
  options_.Check();
  Reset();
}

void ScaleEstimator::Reset() {
  sum_xx_ = sum_yy_ = sum_xy_ = 0.0;
  num_pairs_ = 0;
  num_rejected_ = 0;
  scale_ = options_.initial_scale;
  pair_scales_.clear();
}

double ScaleEstimator::MlScale(double sum_xx, double sum_yy, double sum_xy, double sigma_x,
                               double sigma_y) {
  const double s_xx = sigma_y * sigma_y * sum_xx;
  const double s_yy = sigma_x * sigma_x * sum_yy;
  const double s_xy = sigma_x * sigma_y * sum_xy;
  const double d = s_yy - s_xx;
  const double disc = std::sqrt(d * d + 4.0 * s_xy * s_xy);
  // The same root in the form without cancellation when d < 0 (small sigma_x).
  if (d >= 0.0) return (d + disc) / (2.0 * sigma_x * sigma_x * sum_xy);
  return 2.0 * sigma_y * sigma_y * sum_xy / (disc - d);
}

double ScaleEstimator::NegLogLikelihood(double lambda, double sum_xx, double sum_yy, double sum_xy,
                                        double sigma_x, double sigma_y) {
  return (sum_yy - 2.0 * lambda * sum_xy + lambda * lambda * sum_xx) /
         (2.0 * (sigma_y * sigma_y + lambda * lambda * sigma_x * sigma_x));
}

ScalePairResult ScaleEstimator::AddPair(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  ScalePairResult r;
  if (!x.allFinite() || !y.allFinite()) {
    r.reason = "non-finite displacement";
    return r;
  }
  if (y.norm() < options_.min_metric_m) {
    r.status = ScalePairStatus::kTooShort;
    r.reason =
        fmt::format("metric displacement {:.3f} m below {:.3f} m", y.norm(), options_.min_metric_m);
    return r;
  }
  const double xy = x.dot(y);
  if (!(xy > 0.0)) {
    // Opposite directions: no positive scale explains the pair.
    r.status = ScalePairStatus::kOutlier;
    r.reason = "SLAM and metric displacements point apart";
    ++num_rejected_;
    return r;
  }
  r.pair_scale =
      MlScale(x.squaredNorm(), y.squaredNorm(), xy, options_.sigma_slam, options_.sigma_metric);
  if (ready()) {
    std::vector<double> sorted = pair_scales_;
    const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
    std::nth_element(sorted.begin(), mid, sorted.end());
    const double median = *mid;
    if (r.pair_scale < options_.outlier_low * median ||
        r.pair_scale > options_.outlier_high * median) {
      r.status = ScalePairStatus::kOutlier;
      r.reason =
          fmt::format("pair scale {:.4g} outside [{:.4g}, {:.4g}] (median {:.4g})", r.pair_scale,
                      options_.outlier_low * median, options_.outlier_high * median, median);
      ++num_rejected_;
      return r;
    }
  }
  sum_xx_ += x.squaredNorm();
  sum_yy_ += y.squaredNorm();
  sum_xy_ += xy;
  ++num_pairs_;
  pair_scales_.push_back(r.pair_scale);
  scale_ = MlScale(sum_xx_, sum_yy_, sum_xy_, options_.sigma_slam, options_.sigma_metric);
  r.status = ScalePairStatus::kAccepted;
  return r;
}

double ScaleEstimator::scale_sigma() const {
  if (!ready()) return std::numeric_limits<double>::infinity();
  const double h = 1e-4 * scale_;
  const auto f = [&](double l) {
    return NegLogLikelihood(l, sum_xx_, sum_yy_, sum_xy_, options_.sigma_slam,
                            options_.sigma_metric);
  };
  const double curvature = (f(scale_ + h) - 2.0 * f(scale_) + f(scale_ - h)) / (h * h);
  if (!(curvature > 0.0)) return std::numeric_limits<double>::infinity();
  return 1.0 / std::sqrt(curvature);
}

}  // namespace mavis::fusion
