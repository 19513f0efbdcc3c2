#pragma once

// A point-mass quadrotor for the controller tests and the figure: translational dynamics with
// thrust along the body z axis, linear drag and a constant disturbance force, the attitude a
// first-order lag behind the commanded roll/pitch/yaw, the thrust immediate, every command
// delayed by a link latency. Euler steps of 1 ms. World z up, gravity along -z; R = Rz Ry Rx.

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <utility>

#include <Eigen/Geometry>

#include "mavis/control/cascaded_position_controller.h"

namespace mavis::control::testing {

struct PointMassOptions {
  double mass_kg = 0.05;
  double gravity_mps2 = 9.80665;
  double attitude_time_constant_s = 0.08;
  double latency_s = 0.02;
  Eigen::Vector3d drag_n_per_mps = Eigen::Vector3d(0.010, 0.010, 0.015);
  Eigen::Vector3d disturbance_n = Eigen::Vector3d::Zero();
  double step_s = 0.001;
};

class PointMassQuadrotor {
 public:
  explicit PointMassQuadrotor(const PointMassOptions& o = {}, const Eigen::Vector3d& p0 = {})
      : o_(o), p_(p0) {
    applied_.thrust_n = o.mass_kg * o.gravity_mps2;
  }

  void Send(double t_s, const AttitudeThrustSetpoint& command) {
    queue_.push_back({t_s + o_.latency_s, command});
  }

  // Integrates from the current time to t_s.
  void AdvanceTo(double t_s) {
    while (t_ + 0.5 * o_.step_s < t_s) {
      while (!queue_.empty() && queue_.front().first <= t_ + 1e-12) {
        applied_ = queue_.front().second;
        queue_.pop_front();
      }
      const double h = o_.step_s;
      const double k = 1.0 - std::exp(-h / o_.attitude_time_constant_s);
      roll_ += k * (applied_.roll_rad - roll_);
      pitch_ += k * (applied_.pitch_rad - pitch_);
      if (applied_.yaw_is_rate) {
        yaw_ += h * applied_.yaw_rate_rad_s;
      } else {
        yaw_ += k * std::remainder(applied_.yaw_rad - yaw_, 2.0 * std::numbers::pi);
      }
      const Eigen::Vector3d force = R() * Eigen::Vector3d(0.0, 0.0, applied_.thrust_n) -
                                    o_.drag_n_per_mps.cwiseProduct(v_) + o_.disturbance_n;
      const Eigen::Vector3d a = force / o_.mass_kg - Eigen::Vector3d(0.0, 0.0, o_.gravity_mps2);
      v_ += h * a;
      p_ += h * v_;
      t_ += h;
    }
  }

  Eigen::Matrix3d R() const {
    return (Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch_, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll_, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }

  VehicleState State() const {
    VehicleState s;
    s.t_ns = std::llround(t_ * 1e9);
    s.p_world = p_;
    s.v_world = v_;
    s.R_world_body = SO3d(Eigen::Quaterniond(R()));
    return s;
  }

  const Eigen::Vector3d& p() const { return p_; }
  const Eigen::Vector3d& v() const { return v_; }
  double tilt_rad() const { return std::acos(std::clamp(R()(2, 2), -1.0, 1.0)); }

 private:
  PointMassOptions o_;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  double roll_ = 0.0;
  double pitch_ = 0.0;
  double yaw_ = 0.0;
  double t_ = 0.0;
  AttitudeThrustSetpoint applied_;
  std::deque<std::pair<double, AttitudeThrustSetpoint>> queue_;
};

}  // namespace mavis::control::testing
