#pragma once

// Helpers of the vehicle tests and of the figure tool: an analytic ray caster (a floor with a
// step), an RK4 strapdown integrator for IMU samples and the overlapping Allan deviation.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"
#include "mavis/sensors/measurement.h"
#include "mavis/sim/ray_caster.h"

namespace mavis::sim::testing {

// The floor z = 0 for x < step_x_m and z = step_height_m beyond, with the vertical face of the
// step at x = step_x_m; nothing else.
class StepFloorRayCaster final : public RayCaster {
 public:
  StepFloorRayCaster(double step_x_m, double step_height_m)
      : step_x_(step_x_m), step_height_(step_height_m) {}

  std::optional<RayHit> Cast(const Eigen::Vector3d& origin_world,
                             const Eigen::Vector3d& direction_world,
                             double max_distance_m) const override;
  bool Visible(const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world) const override;

 private:
  double step_x_ = 0.0;
  double step_height_ = 0.0;
};

// The state a strapdown integration carries.
struct NavState {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  SO3d R_world_body;
};

// Integrates IMU samples (body = IMU frame, uniformly spaced) from `initial` at samples[0].t_ns
// with classic RK4 over pairs of sample intervals: samples k, k+1, k+2 are the stage values at
// t, t + h/2 and t + h (h = 2 dt), so no sample is interpolated and the global error is O(h^4).
// Returns the state at every even sample.
std::vector<NavState> IntegrateImuRk4(const std::vector<ImuSample>& samples,
                                      const NavState& initial, double gravity);

// Overlapping Allan deviation of a rate signal sampled every tau0_s, at cluster sizes m
// (tau = m tau0): sigma^2(tau) = sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2 /
// (2 tau^2 (N - 2m)) with theta the integrated signal.
std::vector<double> AllanDeviation(const std::vector<double>& rate, double tau0_s,
                                   const std::vector<int>& cluster_sizes);

}  // namespace mavis::sim::testing
