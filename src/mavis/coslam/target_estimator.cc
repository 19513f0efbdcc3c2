#include "mavis/coslam/target_estimator.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::coslam {

void TargetEstimatorOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(min_points, 1);
  MAVIS_CHECK_OPTION_GT(gate_m, 0.0);
  MAVIS_CHECK_OPTION_GE(smoothing, 0.0);
  MAVIS_CHECK_OPTION_LT(smoothing, 1.0);
  MAVIS_CHECK_OPTION_GT(accel_noise, 0.0);
  MAVIS_CHECK_OPTION_GT(measurement_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_prediction_s, 0.0);
}

int MedoidIndex(std::span<const Eigen::Vector3d> points) {
  int best = -1;
  double best_sum = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    double sum = 0.0;
    for (std::size_t j = 0; j < points.size(); ++j) sum += (points[i] - points[j]).norm();
    if (sum < best_sum) {
      best_sum = sum;
      best = static_cast<int>(i);
    }
  }
  return best;
}

TargetEstimator::TargetEstimator(const TargetEstimatorOptions& options) : options_(options) {
  options_.Check();
}

void TargetEstimator::Reset() {
  has_state_ = false;
  last_ = {};
}

TargetEstimate TargetEstimator::Update(Timestamp t_ns, std::span<const Eigen::Vector3d> points) {
  if (last_.t_ns != 0 && t_ns <= last_.t_ns) {
    throw InputError("target update", 0,
                     fmt::format("time {} ns is not after the previous {} ns", t_ns, last_.t_ns));
  }
  TargetEstimate out;
  out.t_ns = t_ns;

  // Drop a state that has only been predicted for too long: the gate would otherwise hold on
  // to a place the target has left.
  if (has_state_ && ToSeconds(t_ns - t_measured_ns_) > options_.max_prediction_s) {
    has_state_ = false;
  }
  if (has_state_) {
    const double dt = ToSeconds(t_ns - t_state_ns_);
    Eigen::Matrix2d F;
    F << 1.0, dt, 0.0, 1.0;
    Eigen::Matrix2d Q;
    Q << dt * dt * dt * dt / 4.0, dt * dt * dt / 2.0, dt * dt * dt / 2.0, dt * dt;
    Q *= options_.accel_noise;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector2d x = F * x_.row(a).transpose();
      x_.row(a) = x.transpose();
      P_[a] = F * P_[a] * F.transpose() + Q;
    }
    t_state_ns_ = t_ns;
  }

  // Gate against the predicted position (the previous estimate moved on by the velocity).
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (has_state_ && (points[i] - x_.col(0)).norm() > options_.gate_m) {
      out.rejected_indices.push_back(static_cast<int>(i));
    } else {
      kept.push_back(points[i]);
    }
  }
  out.num_points = static_cast<int>(kept.size());

  if (out.num_points >= options_.min_points) {
    const Eigen::Vector3d medoid = kept[MedoidIndex(kept)];
    out.measured = true;
    out.p_medoid_world = medoid;
    const double r = options_.measurement_sigma_m * options_.measurement_sigma_m;
    if (!has_state_) {
      for (int a = 0; a < 3; ++a) {
        x_(a, 0) = medoid[a];
        x_(a, 1) = 0.0;
        P_[a] << r, 0.0, 0.0, 1.0;  // velocity unknown: 1 (m/s)^2
      }
      smoothed_ = medoid;
      has_state_ = true;
      t_state_ns_ = t_ns;
    } else {
      for (int a = 0; a < 3; ++a) {
        const double s = P_[a](0, 0) + r;
        const Eigen::Vector2d k = P_[a].col(0) / s;
        const double innovation = medoid[a] - x_(a, 0);
        x_.row(a) += (k * innovation).transpose();
        P_[a] -= k * P_[a].row(0);
      }
      smoothed_ = options_.smoothing * smoothed_ + (1.0 - options_.smoothing) * medoid;
    }
    t_measured_ns_ = t_ns;
  }

  out.valid = has_state_;
  if (has_state_) {
    out.p_world = x_.col(0);
    out.v_world = x_.col(1);
    out.p_smoothed_world = smoothed_;
    for (int a = 0; a < 3; ++a) out.sigma_p_m[a] = std::sqrt(std::max(0.0, P_[a](0, 0)));
  }
  last_ = out;
  return out;
}

}  // namespace mavis::coslam
