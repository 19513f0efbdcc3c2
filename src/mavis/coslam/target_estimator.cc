#include "mavis/coslam/target_estimator.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <Eigen/Dense>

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
  MAVIS_CHECK_OPTION_GE(radius_m, 0.0);
  MAVIS_CHECK_OPTION_GT(circle_huber_m, 0.0);
  MAVIS_CHECK_OPTION_GE(innovation_gate, 0.0);
  MAVIS_CHECK_OPTION_GE(max_gate_rejections, 1);
  MAVIS_CHECK_OPTION_GE(confirm_measurements, 1);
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

Eigen::Vector3d FitCylinderCentre(std::span<const Eigen::Vector3d> points,
                                  const Eigen::Vector3d& initial, double radius_m, double huber_m) {
  if (points.size() < 3 || !(radius_m > 0.0)) return initial;
  Eigen::Vector2d c = initial.head<2>();
  for (int iteration = 0; iteration < 20; ++iteration) {
    // Gauss-Newton with Huber weights (IRLS) on r_i = |p_i - c| - radius.
    Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (const Eigen::Vector3d& p : points) {
      const Eigen::Vector2d d = p.head<2>() - c;
      const double n = d.norm();
      if (n < 1e-9) continue;
      const double r = n - radius_m;
      const double w = std::abs(r) <= huber_m ? 1.0 : huber_m / std::abs(r);
      const Eigen::Vector2d J = -d / n;  // d r / d c
      H += w * J * J.transpose();
      g += w * J * r;
    }
    // A small damping keeps the step bounded when the points cover only a short arc (the
    // radial direction along the viewing rays is then weakly constrained).
    H += 1e-6 * static_cast<double>(points.size()) * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d step = -H.ldlt().solve(g);
    if (!step.allFinite()) return initial;
    c += step;
    if (step.norm() < 1e-5) break;
  }
  if ((c - initial.head<2>()).norm() > 2.0 * radius_m) return initial;
  return {c.x(), c.y(), initial.z()};
}

TargetEstimator::TargetEstimator(const TargetEstimatorOptions& options) : options_(options) {
  options_.Check();
}

void TargetEstimator::Reset() {
  has_state_ = false;
  gate_rejections_ = 0;
  last_ = {};
}

TargetEstimate TargetEstimator::Update(Timestamp t_ns, std::span<const Eigen::Vector3d> points) {
  return Update(t_ns, points, {});
}

TargetEstimate TargetEstimator::Update(Timestamp t_ns, std::span<const Eigen::Vector3d> points,
                                       std::span<const Eigen::Vector3d> viewpoints) {
  if (!viewpoints.empty() && viewpoints.size() != points.size()) {
    throw InputError("target update", 0,
                     fmt::format("{} viewpoints for {} points", viewpoints.size(), points.size()));
  }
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

  bool pushed_tentative = false;
  // Gate against the predicted position (the previous estimate moved on by the velocity).
  std::vector<Eigen::Vector3d> kept, kept_viewpoints;
  kept.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (has_state_ && (points[i] - x_.col(0)).norm() > options_.gate_m) {
      out.rejected_indices.push_back(static_cast<int>(i));
    } else {
      kept.push_back(points[i]);
      if (!viewpoints.empty()) kept_viewpoints.push_back(viewpoints[i]);
    }
  }
  out.num_points = static_cast<int>(kept.size());

  if (out.num_points >= options_.min_points) {
    const Eigen::Vector3d medoid_point = kept[MedoidIndex(kept)];
    Eigen::Vector3d medoid = medoid_point;
    if (options_.radius_m > 0.0 && !kept_viewpoints.empty()) {
      // The centre lies a radius behind the visible surface along the mean horizontal viewing
      // direction; the circle fit then uses the points' spread around the cylinder.
      Eigen::Vector2d away = Eigen::Vector2d::Zero();
      for (std::size_t i = 0; i < kept.size(); ++i) {
        const Eigen::Vector2d d = (kept[i] - kept_viewpoints[i]).head<2>();
        if (d.norm() > 1e-9) away += d.normalized();
      }
      if (away.norm() > 1e-9) {
        Eigen::Vector3d initial = medoid_point;
        initial.head<2>() += options_.radius_m * away.normalized();
        medoid = FitCylinderCentre(kept, initial, options_.radius_m, options_.circle_huber_m);
      }
    }
    out.p_medoid_world = medoid_point;
    out.p_measured_world = medoid;
    const double r = options_.measurement_sigma_m * options_.measurement_sigma_m;
    bool accept = true;
    bool restarted = false;
    if (has_state_ && options_.innovation_gate > 0.0) {
      double d2 = 0.0;
      for (int a = 0; a < 2; ++a) {
        const double innovation = medoid[a] - x_(a, 0);
        d2 += innovation * innovation / (P_[a](0, 0) + r);
      }
      if (d2 > options_.innovation_gate) {
        accept = false;
        out.gated = true;
        if (++gate_rejections_ >= options_.max_gate_rejections) {
          // The filter lost the target: start again from this measurement (the rejected ones
          // before it confirm it).
          has_state_ = false;
          accept = true;
          restarted = true;
        }
      }
    }
    if (accept && !has_state_ && !restarted) {
      // Confirmation: consecutive measurements that stay together; a break starts over.
      if (tentative_count_ > 0 && (medoid - tentative_last_).norm() > options_.gate_m) {
        tentative_count_ = 0;
      }
      ++tentative_count_;
      tentative_last_ = medoid;
      pushed_tentative = true;
      if (tentative_count_ < options_.confirm_measurements) accept = false;
    }
    out.measured = accept;
    if (accept) gate_rejections_ = 0;
    if (!accept) {
      // Gated: predicted only.
    } else if (!has_state_) {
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
    if (accept) t_measured_ns_ = t_ns;
  }

  // A step without a measurement breaks the sequence; a confirmed track needs none.
  if (has_state_ || !pushed_tentative) tentative_count_ = 0;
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
