#include "mavis/eval/synthetic_trajectory.h"

#include <cmath>
#include <numbers>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

namespace mavis::eval {

namespace {
constexpr double kGravity = 9.80665;  // m/s^2
}  // namespace

void SyntheticFlightOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(duration_s, 0.0);
  MAVIS_CHECK_OPTION_GT(rate_hz, 0.0);
  MAVIS_CHECK_OPTION_GT(half_width_m, 0.0);
  MAVIS_CHECK_OPTION_GT(half_depth_m, 0.0);
  MAVIS_CHECK_OPTION_GT(period_s, 0.0);
  MAVIS_CHECK_OPTION_GE(climb_m, 0.0);
  MAVIS_CHECK_OPTION_GT(climb_period_s, 0.0);
}

Trajectory MakeFigureEightFlight(const SyntheticFlightOptions& options) {
  options.Check();
  const double w = 2.0 * std::numbers::pi / options.period_s;
  const double wz = 2.0 * std::numbers::pi / options.climb_period_s;
  const double a = options.half_width_m;
  const double b = options.half_depth_m;
  const double c = options.climb_m;
  const auto num_poses = static_cast<std::size_t>(std::floor(options.duration_s * options.rate_hz));
  const double dt_ns = 1e9 / options.rate_hz;

  Trajectory trajectory;
  trajectory.reserve(num_poses + 1);
  for (std::size_t k = 0; k <= num_poses; ++k) {
    const Timestamp offset_ns = std::llround(static_cast<double>(k) * dt_ns);
    const double t = ToSeconds(offset_ns);
    const Eigen::Vector3d p(a * std::sin(w * t), b * std::sin(2.0 * w * t),
                            options.height_m + c * std::sin(wz * t));
    const Eigen::Vector3d v(a * w * std::cos(w * t), 2.0 * b * w * std::cos(2.0 * w * t),
                            c * wz * std::cos(wz * t));
    const Eigen::Vector3d acc(-a * w * w * std::sin(w * t),
                              -4.0 * b * w * w * std::sin(2.0 * w * t),
                              -c * wz * wz * std::sin(wz * t));
    // The horizontal speed of this curve never vanishes (cos(wt) = 0 implies cos(2wt) = -1),
    // so the heading is always defined.
    const double yaw = std::atan2(v.y(), v.x());
    const Eigen::Vector3d z_body = (acc + Eigen::Vector3d(0.0, 0.0, kGravity)).normalized();
    const Eigen::Vector3d heading(std::cos(yaw), std::sin(yaw), 0.0);
    const Eigen::Vector3d y_body = z_body.cross(heading).normalized();
    const Eigen::Vector3d x_body = y_body.cross(z_body);
    Eigen::Matrix3d R_world_body;
    R_world_body << x_body, y_body, z_body;
    trajectory.push_back({options.start_ns + offset_ns, SE3d(SO3d::FromMatrix(R_world_body), p)});
  }
  return trajectory;
}

void TrajectoryPerturbation::Check() const {
  MAVIS_CHECK_OPTION_GE(position_noise_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GE(rotation_noise_sigma_rad, 0.0);
  MAVIS_CHECK_OPTION_GE(drift_sigma_m_per_sqrt_s, 0.0);
}

Trajectory PerturbTrajectory(const Trajectory& reference, const TrajectoryPerturbation& options) {
  options.Check();
  // One stream per noise source: changing one sigma leaves the others' draws as they were.
  const Rng base(options.seed);
  Rng position_rng = base.Fork(1);
  Rng rotation_rng = base.Fork(2);
  Rng drift_rng = base.Fork(3);

  Trajectory estimate;
  estimate.reserve(reference.size());
  Eigen::Vector3d drift_m = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < reference.size(); ++k) {
    const StampedPose& pose = reference[k];
    if (k > 0) {
      const double dt_s = ToSeconds(pose.t_ns - reference[k - 1].t_ns);
      drift_m += drift_rng.Gaussian3(options.drift_sigma_m_per_sqrt_s * std::sqrt(dt_s));
    }
    const Eigen::Vector3d p = pose.T_world_x.translation() + drift_m +
                              position_rng.Gaussian3(options.position_noise_sigma_m);
    const SO3d R = pose.T_world_x.rotation() *
                   SO3d::Exp(rotation_rng.Gaussian3(options.rotation_noise_sigma_rad));
    estimate.push_back({pose.t_ns, options.S_est_ref.TransformPose(SE3d(R, p))});
  }
  return estimate;
}

}  // namespace mavis::eval
