#pragma once

// ScaleEstimator: the closed-form maximum-likelihood scale of a monocular SLAM map from pairs of
// displacements over the same interval (Engel et al., RAS 2014; thesis-notes 2.5): x_i measured
// by SLAM (map units), y_i metric (navdata/IMU integration, m), y_i ~ lambda x_i, with isotropic
// noise sigma_slam on x_i and sigma_metric on y_i. The negative log-likelihood with the true
// displacements profiled out is
//
//   f(lambda) = sum |y_i - lambda x_i|^2 / (2 (sigma_metric^2 + lambda^2 sigma_slam^2)),
//
// minimised in closed form by
//   s_xx = sigma_metric^2 sum x'x, s_yy = sigma_slam^2 sum y'y, s_xy = sigma_slam sigma_metric sum
//   x'y lambda* = (s_yy - s_xx + sqrt((s_yy - s_xx)^2 + 4 s_xy^2)) / (2 sigma_slam^2 sum x'y)
// and its 1-sigma is 1 / sqrt(f''(lambda*)) (the observed information).
//
// Pair rules of the thesis code: a pair whose metric displacement is below min_metric_m is
// skipped; the first min_pairs pairs are taken as they come (the scale stays initial_scale until
// there are min_pairs); after that a pair is accepted only if its own lambda lies in
// [outlier_low, outlier_high] x the median of the accepted pairs' lambdas.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace mavis::fusion {

struct ScaleEstimatorOptions {
  double sigma_slam = 0.2;     // map units (the thesis' sigma_PTAM)
  double sigma_metric = 0.01;  // m (sigma_IMU)
  double min_metric_m = 0.05;
  int min_pairs = 5;
  double outlier_low = 0.2;
  double outlier_high = 5.0;
  double initial_scale = 1.0;

  void Check() const;
};

enum class ScalePairStatus { kAccepted, kTooShort, kOutlier, kInvalid };

struct ScalePairResult {
  ScalePairStatus status = ScalePairStatus::kInvalid;
  double pair_scale = 0.0;  // the pair's own ML lambda
  std::string reason;
};

class ScaleEstimator {
 public:
  explicit ScaleEstimator(const ScaleEstimatorOptions& options = {});

  ScalePairResult AddPair(const Eigen::Vector3d& slam_displacement,
                          const Eigen::Vector3d& metric_displacement);
  void Reset();

  bool ready() const { return num_pairs_ >= options_.min_pairs; }
  double scale() const { return ready() ? scale_ : options_.initial_scale; }
  // 1-sigma of scale(); infinity until ready.
  double scale_sigma() const;
  int num_pairs() const { return num_pairs_; }
  int num_rejected() const { return num_rejected_; }
  const ScaleEstimatorOptions& options() const { return options_; }

  // The ML estimate and the profile negative log-likelihood from sums (public for tests).
  static double MlScale(double sum_xx, double sum_yy, double sum_xy, double sigma_x,
                        double sigma_y);
  static double NegLogLikelihood(double lambda, double sum_xx, double sum_yy, double sum_xy,
                                 double sigma_x, double sigma_y);

 private:
  ScaleEstimatorOptions options_;
  double sum_xx_ = 0.0;
  double sum_yy_ = 0.0;
  double sum_xy_ = 0.0;
  int num_pairs_ = 0;
  int num_rejected_ = 0;
  double scale_ = 1.0;
  std::vector<double> pair_scales_;
};

}  // namespace mavis::fusion
