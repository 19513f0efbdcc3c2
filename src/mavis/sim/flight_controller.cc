#include "mavis/sim/flight_controller.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <variant>

#include "mavis/base/errors.h"
#include "mavis/sim/flatness.h"

namespace mavis::sim {

namespace {

// kp, kd of tau s^3 + s^2 + kd s + kp = tau (s + a)(s^2 + 2 zeta w s + w^2).
std::pair<double, double> PlacePoles(double tau, double w, double zeta) {
  const double a = 1.0 / tau - 2.0 * zeta * w;
  return {tau * a * w * w, tau * (2.0 * zeta * w * a + w * w)};
}

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};

}  // namespace

double YawOf(const SO3d& R_world_body) {
  const Eigen::Matrix3d R = R_world_body.matrix();
  return std::atan2(R(1, 0), R(0, 0));
}

SO3d FromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad) {
  return SO3d::RotZ(yaw_rad) * SO3d::RotY(pitch_rad) * SO3d::RotX(roll_rad);
}

Eigen::Vector3d RollPitchYaw(const SO3d& R_world_body) {
  const Eigen::Matrix3d R = R_world_body.matrix();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

FlightController::FlightController(const QuadrotorParams& params, double gravity)
    : params_(params), gravity_(gravity), mixer_(params) {
  params_.Check();
  const double tau = params_.motor_time_constant_s;
  const auto [kp_rp, kd_rp] =
      PlacePoles(tau, params_.gains.roll_pitch_bandwidth_rad_s, params_.gains.damping);
  const auto [kp_y, kd_y] =
      PlacePoles(tau, params_.gains.yaw_bandwidth_rad_s, params_.gains.damping);
  kp_ = Eigen::Vector3d(kp_rp, kp_rp, kp_y);
  kd_ = Eigen::Vector3d(kd_rp, kd_rp, kd_y);
}

Eigen::Vector4d FlightController::Update(const QuadrotorCommand& command,
                                         const QuadrotorState& state, Timestamp t_ns, double dt_s) {
  return std::visit(
      Overloaded{
          [](const MotorsOffCommand&) -> Eigen::Vector4d { return Eigen::Vector4d::Zero(); },
          [&](const RotorSpeedCommand& c) -> Eigen::Vector4d {
            return c.rotor_speed_rad_s.cwiseMax(0.0).cwiseMin(params_.max_rotor_speed_rad_s);
          },
          [&](const ToyDroneCommand& c) { return ToyDrone(c, state, dt_s); },
          [&](const VelocityCommand& c) { return Velocity(c, state); },
          [&](const AttitudeThrustCommand& c) -> Eigen::Vector4d {
            const double yaw = c.yaw_is_rate ? YawOf(state.R_world_body) : c.yaw_rad;
            const Eigen::Vector3d omega_ff =
                c.yaw_is_rate ? Eigen::Vector3d(state.R_world_body.inverse() *
                                                Eigen::Vector3d(0.0, 0.0, c.yaw_rate_rad_s))
                              : Eigen::Vector3d::Zero();
            return Attitude(state, FromRollPitchYaw(c.roll_rad, c.pitch_rad, yaw), omega_ff,
                            c.thrust_n);
          },
          [&](const TrajectoryCommand& c) { return Track(c, state, t_ns); },
      },
      command);
}

Eigen::Vector4d FlightController::Attitude(const QuadrotorState& state, const SO3d& R_d,
                                           const Eigen::Vector3d& omega_ff_body,
                                           double thrust_n) const {
  const Eigen::Vector3d error = (state.R_world_body.inverse() * R_d).Log();
  const Eigen::Vector3d omega_d = kp_.cwiseQuotient(kd_).cwiseProduct(error) + omega_ff_body;
  const Eigen::Vector3d& J = params_.inertia_kg_m2;
  const Eigen::Vector3d& w = state.omega_body;
  const Eigen::Vector3d alpha_d = kd_.cwiseProduct(omega_d - w);
  Wrench wrench;
  wrench.thrust_n = std::max(0.0, thrust_n);
  wrench.torque_body = J.cwiseProduct(alpha_d) + w.cross(J.cwiseProduct(w));
  return mixer_.SpeedsFromWrench(wrench);
}

Eigen::Vector3d FlightController::DragWorld(const QuadrotorState& state) const {
  const Eigen::Vector3d v_body = state.R_world_body.inverse() * state.v_world;
  return state.R_world_body * (-params_.linear_drag_n_per_mps.cwiseProduct(v_body));
}

Eigen::Vector4d FlightController::ToyDrone(const ToyDroneCommand& command,
                                           const QuadrotorState& state, double dt_s) {
  const QuadrotorLimits& lim = params_.limits;
  auto unit = [](double u) { return std::clamp(u, -1.0, 1.0); };
  // Exact discretisation of x' = (u - x) / tau over dt; tau = 0 passes u through.
  auto first_order = [dt_s](double& x, double u, double tau) {
    x = tau > 0.0 ? u + (x - u) * std::exp(-dt_s / tau) : u;
  };
  first_order(roll_filtered_, unit(command.roll) * lim.max_tilt_rad, lim.attitude_time_constant_s);
  first_order(pitch_filtered_, unit(command.pitch) * lim.max_tilt_rad,
              lim.attitude_time_constant_s);
  first_order(yaw_rate_filtered_, unit(command.yaw_rate) * lim.max_yaw_rate_rad_s,
              lim.yaw_rate_time_constant_s);
  const double vz = unit(command.vertical_speed);
  const double vz_d = vz * (vz >= 0.0 ? lim.max_climb_rate_mps : lim.max_descent_rate_mps);
  const double az_d = params_.gains.vertical_speed_gain * (vz_d - state.v_world.z());

  const SO3d R_d = FromRollPitchYaw(roll_filtered_, pitch_filtered_, YawOf(state.R_world_body));
  const Eigen::Vector3d z_body = state.R_world_body * Eigen::Vector3d::UnitZ();
  // The vertical loop holds the commanded climb rate whatever the tilt (as the AR.Drone does):
  // thrust = m (g + az) / cos(tilt), with the drag the autopilot knows about compensated.
  const double vertical_force = params_.mass_kg * (gravity_ + az_d) - DragWorld(state).z();
  const double thrust = vertical_force / std::max(z_body.z(), 0.3);
  const Eigen::Vector3d omega_ff =
      state.R_world_body.inverse() * Eigen::Vector3d(0.0, 0.0, yaw_rate_filtered_);
  return Attitude(state, R_d, omega_ff, thrust);
}

Eigen::Vector4d FlightController::Velocity(const VelocityCommand& command,
                                           const QuadrotorState& state) const {
  const QuadrotorLimits& lim = params_.limits;
  const double yaw = HeadingOf(state.R_world_body);
  Eigen::Vector3d v_d = SO3d::RotZ(yaw) * command.v_heading;
  const double horizontal = v_d.head<2>().norm();
  if (horizontal > lim.max_horizontal_speed_mps) {
    v_d.head<2>() *= lim.max_horizontal_speed_mps / horizontal;
  }
  v_d.z() = std::clamp(v_d.z(), -lim.max_descent_rate_mps, lim.max_climb_rate_mps);
  Eigen::Vector3d a_d = params_.gains.velocity_gain * (v_d - state.v_world);
  a_d.z() = params_.gains.vertical_speed_gain * (v_d.z() - state.v_world.z());
  const Eigen::Vector3d force =
      params_.mass_kg * (a_d + Eigen::Vector3d(0.0, 0.0, gravity_)) - DragWorld(state);
  const double yaw_rate =
      std::clamp(command.yaw_rate_rad_s, -lim.max_yaw_rate_rad_s, lim.max_yaw_rate_rad_s);
  const Eigen::Vector3d omega_ff =
      state.R_world_body.inverse() * Eigen::Vector3d(0.0, 0.0, yaw_rate);
  return FlyThrustVector(force, yaw, omega_ff, state);
}

Eigen::Vector4d FlightController::Track(const TrajectoryCommand& command,
                                        const QuadrotorState& state, Timestamp t_ns) const {
  MAVIS_CHECK(command.reference != nullptr, "trajectory command without a reference");
  const double t_s = ToSeconds(t_ns - command.start_ns);
  const FlatOutput ref = command.reference->Evaluate(t_s);
  const QuadrotorGains& g = params_.gains;
  const Eigen::Vector3d a_d = ref.a_world + g.position_gain * (ref.p_world - state.p_world) +
                              g.position_damping_gain * (ref.v_world - state.v_world);
  const Eigen::Vector3d force =
      params_.mass_kg * (a_d + Eigen::Vector3d(0.0, 0.0, gravity_)) - DragWorld(state);
  // Feed-forward body rates of the reference, expressed in the current body frame.
  const KinematicState ref_state = StateFromFlatOutput(ref, t_ns, gravity_);
  const Eigen::Vector3d omega_ff =
      state.R_world_body.inverse() * (ref_state.T_world_body.rotation() * ref_state.omega_body);
  return FlyThrustVector(force, ref.yaw_rad, omega_ff, state);
}

Eigen::Vector4d FlightController::FlyThrustVector(const Eigen::Vector3d& force_world,
                                                  double yaw_rad,
                                                  const Eigen::Vector3d& omega_ff_body,
                                                  const QuadrotorState& state) const {
  Eigen::Vector3d f = force_world;
  f.z() = std::max(f.z(), 0.1 * params_.mass_kg * gravity_);  // never ask to fly upside down
  // Tilt limit: shrink the horizontal part, keep the vertical one.
  const double max_horizontal = f.z() * std::tan(params_.limits.max_tilt_rad);
  const double horizontal = f.head<2>().norm();
  if (horizontal > max_horizontal) f.head<2>() *= max_horizontal / horizontal;
  const SO3d R_d = AttitudeFromThrustAndYaw(f, yaw_rad);
  const double thrust = f.dot(state.R_world_body * Eigen::Vector3d::UnitZ());
  return Attitude(state, R_d, omega_ff_body, thrust);
}

}  // namespace mavis::sim
