#include "vehicle_test_util.h"

#include <cmath>
#include <limits>

#include "mavis/base/errors.h"
#include "mavis/base/timestamp.h"

namespace mavis::sim::testing {

std::optional<RayHit> StepFloorRayCaster::Cast(const Eigen::Vector3d& origin_world,
                                               const Eigen::Vector3d& direction_world,
                                               double max_distance_m) const {
  const Eigen::Vector3d d = direction_world.normalized();
  std::optional<RayHit> best;
  auto consider = [&](double s, const Eigen::Vector3d& normal) {
    if (!(s > 0.0 && s <= max_distance_m)) return;
    if (best && best->distance_m <= s) return;
    RayHit hit;
    hit.distance_m = s;
    hit.point_world = origin_world + s * d;
    hit.normal_world = normal.dot(d) < 0.0 ? normal : Eigen::Vector3d(-normal);
    hit.mesh_index = 0;
    best = hit;
  };
  if (d.z() != 0.0) {
    const double s_low = -origin_world.z() / d.z();
    if (origin_world.x() + s_low * d.x() < step_x_) consider(s_low, Eigen::Vector3d::UnitZ());
    const double s_high = (step_height_ - origin_world.z()) / d.z();
    if (origin_world.x() + s_high * d.x() >= step_x_) consider(s_high, Eigen::Vector3d::UnitZ());
  }
  if (d.x() != 0.0) {
    const double s_face = (step_x_ - origin_world.x()) / d.x();
    const double z = origin_world.z() + s_face * d.z();
    if (z >= 0.0 && z <= step_height_) consider(s_face, -Eigen::Vector3d::UnitX());
  }
  return best;
}

bool StepFloorRayCaster::Visible(const Eigen::Vector3d& a_world,
                                 const Eigen::Vector3d& b_world) const {
  const double length = (b_world - a_world).norm();
  const auto hit = Cast(a_world, b_world - a_world, length);
  return !hit || hit->distance_m >= length - 1e-9;
}

namespace {

struct NavRate {
  Eigen::Vector3d dp, dv;
  Eigen::Vector4d dq;
};

NavRate Rate(const NavState& s, const ImuSample& imu, double gravity) {
  NavRate r;
  r.dp = s.v_world;
  r.dv = s.R_world_body * imu.accel_body - Eigen::Vector3d(0.0, 0.0, gravity);
  const Eigen::Vector3d& w = imu.omega_body;
  r.dq =
      0.5 * (s.R_world_body.quaternion() * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z())).coeffs();
  return r;
}

NavState Advance(const NavState& s0, const NavRate& r, double dt) {
  NavState s;
  s.p_world = s0.p_world + dt * r.dp;
  s.v_world = s0.v_world + dt * r.dv;
  Eigen::Quaterniond q;
  q.coeffs() = s0.R_world_body.quaternion().coeffs() + dt * r.dq;
  s.R_world_body = SO3d(q);
  return s;
}

}  // namespace

std::vector<NavState> IntegrateImuRk4(const std::vector<ImuSample>& samples,
                                      const NavState& initial, double gravity) {
  MAVIS_CHECK(samples.size() >= 3, "{} samples", samples.size());
  std::vector<NavState> states = {initial};
  for (std::size_t k = 0; k + 2 < samples.size(); k += 2) {
    const double h = ToSeconds(samples[k + 2].t_ns - samples[k].t_ns);
    const NavState& s0 = states.back();
    const NavRate k1 = Rate(s0, samples[k], gravity);
    const NavRate k2 = Rate(Advance(s0, k1, 0.5 * h), samples[k + 1], gravity);
    const NavRate k3 = Rate(Advance(s0, k2, 0.5 * h), samples[k + 1], gravity);
    const NavRate k4 = Rate(Advance(s0, k3, h), samples[k + 2], gravity);
    NavRate sum;
    sum.dp = (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp) / 6.0;
    sum.dv = (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv) / 6.0;
    sum.dq = (k1.dq + 2.0 * k2.dq + 2.0 * k3.dq + k4.dq) / 6.0;
    states.push_back(Advance(s0, sum, h));
  }
  return states;
}

std::vector<double> AllanDeviation(const std::vector<double>& rate, double tau0_s,
                                   const std::vector<int>& cluster_sizes) {
  std::vector<double> theta(rate.size() + 1, 0.0);
  for (std::size_t i = 0; i < rate.size(); ++i) theta[i + 1] = theta[i] + rate[i] * tau0_s;
  const std::size_t n = theta.size();
  std::vector<double> deviations;
  for (const int m : cluster_sizes) {
    MAVIS_CHECK(m > 0 && 2 * static_cast<std::size_t>(m) < n, "cluster size {} for {} samples", m,
                rate.size());
    double sum = 0.0;
    for (std::size_t k = 0; k + 2 * m < n; ++k) {
      const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
      sum += d * d;
    }
    const double tau = m * tau0_s;
    deviations.push_back(std::sqrt(sum / (2.0 * tau * tau * static_cast<double>(n - 2 * m))));
  }
  return deviations;
}

}  // namespace mavis::sim::testing
