#include "mavis/sim/quadrotor.h"

#include <cmath>
#include <utility>

#include "mavis/base/errors.h"

namespace mavis::sim {

namespace {

// q' = q (0, omega) / 2, as a 4-vector (Eigen coefficient order x, y, z, w).
Eigen::Vector4d QuaternionRate(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega) {
  const Eigen::Quaterniond rate = q * Eigen::Quaterniond(0.0, omega.x(), omega.y(), omega.z());
  return 0.5 * rate.coeffs();
}

SO3d Level(const SO3d& R) { return SO3d::RotZ(YawOf(R)); }

}  // namespace

void QuadrotorOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(step_ns, 0);
  MAVIS_CHECK_OPTION_GT(gravity_mps2, 0.0);
}

Quadrotor::Quadrotor(const QuadrotorParams& params, const QuadrotorOptions& options)
    : params_(params),
      options_(options),
      mixer_(params),
      controller_(params, options.gravity_mps2),
      commands_(FromSeconds(params.command_latency_s)) {
  params_.Check();
  options_.Check();
  grid_ns_ = now_ns_ = options_.start_ns;
  QuadrotorState& s = grid_.state;
  s.p_world = options_.T_world_body_initial.translation();
  s.R_world_body = options_.T_world_body_initial.rotation();
  if (options_.start_on_ground) {
    s.p_world.z() = FloorAt(s.p_world);
    s.R_world_body = Level(s.R_world_body);
    grid_.on_ground = true;
    active_command_ = MotorsOffCommand{};
  } else {
    s.v_world = options_.v_world_initial;
    if (!options_.rotors_start_stopped) {
      s.rotor_speed_rad_s.setConstant(params_.HoverRotorSpeed(options_.gravity_mps2));
    }
    active_command_ = VelocityCommand{};
  }
  current_ = grid_;
}

void Quadrotor::SetFloor(std::function<double(double, double)> floor_height_m) {
  floor_ = std::move(floor_height_m);
  // Re-seat a vehicle that has not moved yet on the new floor.
  if (grid_.on_ground && grid_ns_ == options_.start_ns) {
    grid_.state.p_world.z() = FloorAt(grid_.state.p_world);
    current_ = grid_;
  }
}

double Quadrotor::FloorAt(const Eigen::Vector3d& p) const {
  return floor_ ? floor_(p.x(), p.y()) : options_.floor_height_m;
}

void Quadrotor::SendCommand(Timestamp sent_ns, QuadrotorCommand command) {
  MAVIS_CHECK(sent_ns >= now_ns_, "command sent at {} ns, in the past of {} ns", sent_ns, now_ns_);
  commands_.Push(sent_ns, std::move(command));
}

Quadrotor::Derivative Quadrotor::Evaluate(const QuadrotorState& s) const {
  const Wrench wrench = mixer_.WrenchFromSpeeds(s.rotor_speed_rad_s);
  const SO3d& R = s.R_world_body;
  const Eigen::Vector3d v_body = R.inverse() * s.v_world;
  const Eigen::Vector3d force_body = Eigen::Vector3d(0.0, 0.0, wrench.thrust_n) -
                                     params_.linear_drag_n_per_mps.cwiseProduct(v_body);
  const Eigen::Vector3d& J = params_.inertia_kg_m2;
  const Eigen::Vector3d& w = s.omega_body;
  Derivative d;
  d.dp = s.v_world;
  d.dv = R * force_body / params_.mass_kg - Eigen::Vector3d(0.0, 0.0, options_.gravity_mps2);
  d.domega = (wrench.torque_body - w.cross(J.cwiseProduct(w))).cwiseQuotient(J);
  d.omega = w;
  d.dw = (rotor_commands_ - s.rotor_speed_rad_s) / params_.motor_time_constant_s;
  return d;
}

Quadrotor::Phase Quadrotor::Step(const Phase& phase, double h) const {
  if (phase.on_ground) return StepGround(phase, h);
  const QuadrotorState& s0 = phase.state;
  const Eigen::Quaterniond q0 = s0.R_world_body.quaternion();
  auto advance = [&](const Derivative& d, double dt) {
    QuadrotorState s = s0;
    s.p_world += dt * d.dp;
    s.v_world += dt * d.dv;
    Eigen::Quaterniond q;
    q.coeffs() = q0.coeffs() + dt * QuaternionRate(q0, d.omega);
    s.R_world_body = SO3d(q);
    s.omega_body += dt * d.domega;
    s.rotor_speed_rad_s += dt * d.dw;
    return s;
  };
  // RK4 with the quaternion integrated as a 4-vector and normalised at the end; the stage
  // quaternions are normalised by SO3d before the dynamics see them.
  const Derivative k1 = Evaluate(s0);
  const QuadrotorState s1 = advance(k1, 0.5 * h);
  const Derivative k2 = Evaluate(s1);
  const QuadrotorState s2 = advance(k2, 0.5 * h);
  const Derivative k3 = Evaluate(s2);
  const QuadrotorState s3 = advance(k3, h);
  const Derivative k4 = Evaluate(s3);
  const Eigen::Quaterniond q1 = s1.R_world_body.quaternion();
  const Eigen::Quaterniond q2 = s2.R_world_body.quaternion();
  const Eigen::Quaterniond q3 = s3.R_world_body.quaternion();
  Phase next;
  QuadrotorState& s = next.state;
  s.p_world = s0.p_world + h / 6.0 * (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp);
  s.v_world = s0.v_world + h / 6.0 * (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv);
  Eigen::Quaterniond q;
  q.coeffs() =
      q0.coeffs() + h / 6.0 *
                        (QuaternionRate(q0, k1.omega) + 2.0 * QuaternionRate(q1, k2.omega) +
                         2.0 * QuaternionRate(q2, k3.omega) + QuaternionRate(q3, k4.omega));
  s.R_world_body = SO3d(q);
  s.omega_body =
      s0.omega_body + h / 6.0 * (k1.domega + 2.0 * k2.domega + 2.0 * k3.domega + k4.domega);
  s.rotor_speed_rad_s =
      s0.rotor_speed_rad_s + h / 6.0 * (k1.dw + 2.0 * k2.dw + 2.0 * k3.dw + k4.dw);

  const double floor = FloorAt(s.p_world);
  if (s.p_world.z() < floor) {
    // Touch-down: no penetration, no bounce, feet flat on the floor.
    s.p_world.z() = floor;
    s.v_world.z() = std::max(0.0, s.v_world.z());
    s.R_world_body = Level(s.R_world_body);
    s.omega_body.setZero();
    next.on_ground = true;
  }
  return next;
}

Quadrotor::Phase Quadrotor::StepGround(const Phase& phase, double h) const {
  const QuadrotorState& s0 = phase.state;
  const double weight = params_.mass_kg * options_.gravity_mps2;
  const double lift = mixer_.WrenchFromSpeeds(s0.rotor_speed_rad_s).thrust_n;
  if (lift > weight) {
    Phase flying = phase;
    flying.on_ground = false;
    return Step(flying, h);
  }
  Phase next = phase;
  QuadrotorState& s = next.state;
  // Rotor speeds follow their first-order response exactly.
  const double decay = std::exp(-h / params_.motor_time_constant_s);
  s.rotor_speed_rad_s = rotor_commands_ + (s0.rotor_speed_rad_s - rotor_commands_) * decay;
  // Coulomb friction from the normal force the rotors leave on the feet.
  const double decel = params_.ground_friction * (weight - lift) / params_.mass_kg;
  Eigen::Vector3d v = s0.v_world;
  v.z() = 0.0;
  const double speed = v.norm();
  const double new_speed = std::max(0.0, speed - decel * h);
  const Eigen::Vector3d v_new = speed > 0.0 ? Eigen::Vector3d(v * (new_speed / speed)) : v;
  s.p_world += 0.5 * h * (v + v_new);
  s.v_world = v_new;
  s.omega_body.setZero();
  const double floor = FloorAt(s.p_world);
  if (s.p_world.z() <= floor) {
    s.p_world.z() = floor;
  } else {
    next.on_ground = false;  // slid off an edge: it falls from here
  }
  return next;
}

void Quadrotor::EnsureControl() {
  if (control_ready_) return;
  if (auto command = commands_.PopLatest(grid_ns_)) active_command_ = std::move(*command);
  rotor_commands_ =
      controller_.Update(active_command_, grid_.state, grid_ns_, ToSeconds(options_.step_ns));
  control_ready_ = true;
}

void Quadrotor::StepGrid() {
  EnsureControl();
  grid_ = Step(grid_, ToSeconds(options_.step_ns));
  grid_ns_ += options_.step_ns;
  control_ready_ = false;
}

void Quadrotor::AdvanceTo(Timestamp t_ns) {
  MAVIS_CHECK(t_ns >= now_ns_, "cannot go back from {} ns to {} ns", now_ns_, t_ns);
  while (grid_ns_ + options_.step_ns <= t_ns) StepGrid();
  if (t_ns > grid_ns_) {
    EnsureControl();
    current_ = Step(grid_, ToSeconds(t_ns - grid_ns_));
  } else {
    current_ = grid_;
  }
  now_ns_ = t_ns;
}

KinematicState Quadrotor::kinematics() const {
  const QuadrotorState& s = current_.state;
  KinematicState k;
  k.t_ns = now_ns_;
  k.T_world_body = SE3d(s.R_world_body, s.p_world);
  k.v_world = s.v_world;
  if (current_.on_ground) {
    const double weight = params_.mass_kg * options_.gravity_mps2;
    const double lift = mixer_.WrenchFromSpeeds(s.rotor_speed_rad_s).thrust_n;
    const double speed = s.v_world.head<2>().norm();
    if (speed > 0.0 && lift < weight) {
      const double decel = params_.ground_friction * (weight - lift) / params_.mass_kg;
      k.a_world = -decel * s.v_world / speed;
      k.a_world.z() = 0.0;
    }
    return k;
  }
  const Derivative d = Evaluate(s);
  k.a_world = d.dv;
  k.omega_body = s.omega_body;
  k.alpha_body = d.domega;
  return k;
}

}  // namespace mavis::sim
