#include "mavis/vo/gyro_integrator.h"

#include <algorithm>
#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::vo {
namespace {

constexpr double kGravity = 9.80665;  // m/s^2

// The gyro rate at time t: linear between the samples around it, held outside.
Eigen::Vector3d RateAt(std::span<const ImuSample> samples, Timestamp t) {
  if (t <= samples.front().t_ns) return samples.front().omega_body;
  if (t >= samples.back().t_ns) return samples.back().omega_body;
  const auto next = std::upper_bound(samples.begin(), samples.end(), t,
                                     [](Timestamp v, const ImuSample& s) { return v < s.t_ns; });
  const auto prev = next - 1;
  const double span = static_cast<double>(next->t_ns - prev->t_ns);
  const double a = span > 0.0 ? static_cast<double>(t - prev->t_ns) / span : 0.0;
  return (1.0 - a) * prev->omega_body + a * next->omega_body;
}

SO3d FromGravity(const Eigen::Vector3d& up_body) {
  // up_body = R_level_body^T e_z = (-sin p, sin r cos p, cos r cos p).
  const double roll = std::atan2(up_body.y(), up_body.z());
  const double pitch = std::atan2(-up_body.x(), std::hypot(up_body.y(), up_body.z()));
  return SO3d::RotY(pitch) * SO3d::RotX(roll);
}

}  // namespace

GyroIntegration IntegrateGyro(std::span<const ImuSample> samples, Timestamp t1_ns, Timestamp t2_ns,
                              const Eigen::Vector3d& gyro_bias, double max_gap_s) {
  GyroIntegration out;
  for (size_t i = 1; i < samples.size(); ++i) {
    MAVIS_CHECK(samples[i].t_ns >= samples[i - 1].t_ns, "gyro samples out of order at {}", i);
  }
  if (t2_ns < t1_ns) {
    out.message = fmt::format("interval ends {} s before it starts", ToSeconds(t1_ns - t2_ns));
    return out;
  }
  if (samples.empty()) {
    out.message = "no gyro samples";
    return out;
  }
  // Breakpoints: t1, the samples strictly inside, t2.
  std::vector<Timestamp> times;
  times.push_back(t1_ns);
  for (const ImuSample& s : samples) {
    if (s.t_ns > t1_ns && s.t_ns < t2_ns) times.push_back(s.t_ns);
    if (s.t_ns >= t1_ns && s.t_ns <= t2_ns) ++out.num_samples;
  }
  times.push_back(t2_ns);
  // Coverage: the longest span the interpolation bridges. The relevant samples are the last
  // one at or before t1, those inside, and the first one at or after t2; an end of the
  // interval without such a sample counts from the end itself.
  std::vector<Timestamp> support;
  const auto after_t1 =
      std::upper_bound(samples.begin(), samples.end(), t1_ns,
                       [](Timestamp v, const ImuSample& s) { return v < s.t_ns; });
  if (after_t1 == samples.begin()) {
    support.push_back(t1_ns);
  } else {
    support.push_back((after_t1 - 1)->t_ns);
  }
  auto it = after_t1;
  for (; it != samples.end() && it->t_ns < t2_ns; ++it) support.push_back(it->t_ns);
  support.push_back(it != samples.end() ? it->t_ns : t2_ns);
  for (size_t k = 1; k < support.size(); ++k) {
    out.max_gap_s = std::max(out.max_gap_s, ToSeconds(support[k] - support[k - 1]));
  }
  if (out.max_gap_s > max_gap_s) {
    out.message = fmt::format("gyro samples leave a gap of {:.1f} ms in ({}, {}], limit {:.1f} ms",
                              1e3 * out.max_gap_s, FormatSeconds(t1_ns), FormatSeconds(t2_ns),
                              1e3 * max_gap_s);
    return out;
  }

  SO3d R;
  Eigen::Vector3d w_prev = RateAt(samples, times.front()) - gyro_bias;
  for (size_t k = 1; k < times.size(); ++k) {
    const Eigen::Vector3d w_next = RateAt(samples, times[k]) - gyro_bias;
    const double dt = ToSeconds(times[k] - times[k - 1]);
    if (dt > 0.0) R = R * SO3d::Exp(0.5 * (w_prev + w_next) * dt);
    w_prev = w_next;
  }
  out.R_b1_b2 = R;
  out.ok = true;
  return out;
}

std::optional<SO3d> TiltFromAccelerometer(std::span<const ImuSample> samples) {
  if (samples.empty()) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const ImuSample& s : samples) mean += s.accel_body;
  mean /= static_cast<double>(samples.size());
  if (!mean.allFinite() || std::abs(mean.norm() - kGravity) > 0.3 * kGravity) return std::nullopt;
  return FromGravity(mean);
}

SO3d LevelFromAttitude(const SO3d& R_world_body) {
  return FromGravity(R_world_body.inverse() * Eigen::Vector3d::UnitZ());
}

}  // namespace mavis::vo
