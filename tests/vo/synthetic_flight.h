#pragma once

// Test helper (also used by bench_vo and the docs figure): the inputs FlowOdometry gets on a
// flight over a SyntheticFloor, with the ground truth. Frame k is at start + k / frame rate;
// it carries the gyro samples and sonar readings of (t_{k-1}, t_k] (the first frame: of the
// 0.1 s before it), the true attitude, and the true mean velocity over the interval in the
// heading frame.

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mavis/sensors/calibration.h"
#include "mavis/vo/flow_odometry.h"
#include "synthetic_floor.h"

namespace mavis::vo::testing {

struct SyntheticFlightOptions {
  int width = 160;
  int height = 120;
  std::shared_ptr<const CameraModel> camera;  // null: TestPinhole(width, height)
  SE3d T_body_cam = DownwardCameraMount();
  SE3d T_body_sonar = SE3d(SO3d::RotX(3.14159265358979323846), Eigen::Vector3d::Zero());
  double frame_rate_hz = 50.0;
  double imu_rate_hz = 200.0;
  double sonar_rate_hz = 25.0;
  double start_s = 1.0;
  ConstantTwistMotion motion;  // its t0_ns is set to the first frame's time
  FloorProfile floor;
};

struct SyntheticFrame {
  ImageFrame frame;
  std::vector<ImuSample> imu;
  std::vector<RangeSample> ranges;
  std::optional<SO3d> R_world_body;  // the true attitude; tests may remove it
  Timestamp t_prev_ns = 0;
  Eigen::Vector3d v_heading_true = Eigen::Vector3d::Zero();  // over (t_prev, t]

  // The FlowOdometry input (views into this frame's vectors).
  FlowOdometryInput Input() const;
};

class SyntheticFlight {
 public:
  SyntheticFlight(const SyntheticFloor& floor, const SyntheticFlightOptions& options);

  CameraCalibration calibration() const;
  FlowOdometryOptions odometry_options() const;  // defaults with this flight's sonar mount
  Timestamp FrameTime(int k) const;
  SyntheticFrame Frame(int k) const;
  const SyntheticFlightOptions& options() const { return options_; }

 private:
  const SyntheticFloor& floor_;
  SyntheticFlightOptions options_;
  CameraRays rays_;
};

}  // namespace mavis::vo::testing
