#pragma once

// RotorMixer: the X-configuration rotor geometry and its allocation between rotor thrusts and
// the body wrench (collective thrust along body z, torques about body x, y, z).
//
// Rotors (body frame, d = arm / sqrt(2)): 0 front-right (d, -d), 1 front-left (d, d),
// 2 rear-left (-d, d), 3 rear-right (-d, -d). Rotors 0 and 2 spin counter-clockwise seen from
// above, 1 and 3 clockwise; a rotor's drag torque on the body opposes its spin:
// tau_z = sum_i -s_i (k_m / k_f) T_i with s = (+1, -1, +1, -1).

#include <array>

#include <Eigen/Core>

#include "mavis/sim/quadrotor_params.h"

namespace mavis::sim {

struct Wrench {
  double thrust_n = 0.0;                                  // along body z
  Eigen::Vector3d torque_body = Eigen::Vector3d::Zero();  // N m
};

class RotorMixer {
 public:
  explicit RotorMixer(const QuadrotorParams& params);

  // The wrench of rotors spinning at the given speeds (rad/s).
  Wrench WrenchFromSpeeds(const Eigen::Vector4d& rotor_speed_rad_s) const;

  // Rotor speed set points for a desired wrench, within [min, max] rotor speed. When the wrench
  // is out of reach, yaw torque is given up first, then collective thrust is shifted to keep
  // the roll/pitch torques, then those are scaled down (attitude keeps the vehicle upright).
  Eigen::Vector4d SpeedsFromWrench(const Wrench& wrench) const;

  const std::array<Eigen::Vector3d, 4>& rotor_positions_body() const { return positions_; }
  const std::array<double, 4>& spin_directions() const { return spins_; }

 private:
  Eigen::Vector4d ThrustsFromWrench(double thrust, const Eigen::Vector3d& torque) const;

  double k_f_ = 0.0;
  double k_m_ = 0.0;
  double min_thrust_ = 0.0;  // per rotor
  double max_thrust_ = 0.0;
  std::array<Eigen::Vector3d, 4> positions_;
  std::array<double, 4> spins_ = {1.0, -1.0, 1.0, -1.0};
  Eigen::Matrix4d allocation_;  // [T; tau] = A * rotor thrusts
  Eigen::Matrix4d allocation_inverse_;
};

}  // namespace mavis::sim
