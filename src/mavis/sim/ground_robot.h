#pragma once

// GroundRobot: a differential-drive robot moving as a unicycle on a flat floor (the thesis'
// iRobot-Create-based "Chatterbox" robots, ch. 5). The body frame sits on the floor between the
// wheels, x forward, z up; sensors are mounted at their own T_body_sensor and read the body's
// KinematicState (AttachedFrame gives the mount's motion).
//
// Each step the commanded (v, omega) is clamped to the speed limits and to the wheel limit
// |v| + |omega| b / 2 <= max_wheel_speed (scaling both down together, so curvature is kept), and
// the actual (v, omega) move towards it at most at the acceleration limits; the pose follows the
// exact arc of the step's mean (v, omega).

#include <string>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"
#include "mavis/sim/delay_line.h"
#include "mavis/sim/kinematic_state.h"

namespace mavis::sim {

struct GroundRobotParams {
  std::string name = "create";
  double wheel_base_m = 0.258;
  double max_wheel_speed_mps = 0.5;
  double max_linear_speed_mps = 0.5;
  double max_angular_speed_rad_s = 3.8;  // 2 max_wheel_speed / wheel_base, spinning in place
  double max_linear_accel_mps2 = 1.0;
  double max_angular_accel_rad_s2 = 6.0;
  double command_latency_s = 0.0;

  void Check() const;
};

// iRobot Create (Open Interface: wheel speeds within +-500 mm/s; 258 mm between the wheels).
GroundRobotParams IRobotCreate();

struct UnicycleCommand {
  double v_mps = 0.0;
  double omega_rad_s = 0.0;
};

struct GroundRobotOptions {
  Timestamp step_ns = 5'000'000;  // 200 Hz
  Timestamp start_ns = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double floor_height_m = 0.0;

  void Check() const;
};

class GroundRobot {
 public:
  explicit GroundRobot(const GroundRobotParams& params = IRobotCreate(),
                       const GroundRobotOptions& options = {});

  // Takes effect at sent_ns + command_latency_s (at the next step), held until the next one.
  void SendCommand(Timestamp sent_ns, const UnicycleCommand& command);
  // Steps on the fixed grid; times between grid points are reached by a partial step that is
  // not kept (as Quadrotor::AdvanceTo).
  void AdvanceTo(Timestamp t_ns);

  Timestamp time_ns() const { return now_ns_; }
  SE3d T_world_body() const;
  KinematicState kinematics() const;
  double v_mps() const { return current_.v; }
  double omega_rad_s() const { return current_.omega; }
  const GroundRobotParams& params() const { return params_; }

 private:
  struct State {
    double x = 0.0, y = 0.0, yaw = 0.0;
    double v = 0.0, omega = 0.0;
    double dv = 0.0, domega = 0.0;  // accelerations of the last step
  };
  State Step(const State& s, double h) const;

  GroundRobotParams params_;
  GroundRobotOptions options_;
  DelayLine<UnicycleCommand> commands_;
  UnicycleCommand command_;  // clamped
  State grid_;
  State current_;
  Timestamp grid_ns_ = 0;
  Timestamp now_ns_ = 0;
};

}  // namespace mavis::sim
