#pragma once

// FlyPlan: a simulated Parrot Bebop 2 flying a capture plan on its own onboard estimate (thesis
// ch. 6: "the vehicle follows each plan with the control module on its estimated state"). The
// plan is a polyline of waypoints (nbv::NbvPlan::path_world) and the camera poses to capture at
// some of its vertices (nbv::PlannedView::T_world_cam).
//
//   World (quadrotor preset, empty scene, no cameras)
//     ──imu0 (200 Hz)──────► AttitudeFilter (roll, pitch; yaw from the gyro) ─R─┐
//     ──navdata0 (200 Hz)──► yaw (complementary) + v_heading ─Rz(yaw)─► FlowKalmanFilter
//     ──altimeter0 (50 Hz barometer)──────────────────────────────────► (IMU-predicted)
//   legs (control::ReferencePath from stop to stop) ─Sample(t + reference_lead_s)─┐
//   estimate ────────────────────────────────────────► CascadedPositionController ◄┘
//     ─► tilt, vertical-speed set point, yaw rate ─► ToyDroneCommand (the Bebop's PCMD)
//
// The controller and the capture logic see only the estimate; the true state is read from the
// World for the records (capture poses, flown path, errors). The reference stops at every
// capture vertex; a capture is taken once the reference has arrived and the estimate has stayed
// within capture_tolerance_m of the requested position, below capture_max_speed_mps and within
// capture_yaw_tolerance_rad of the requested yaw for settle_s. A capture not taken within
// capture_timeout_s of the reference's arrival is reported (captured = false) and the flight
// goes on to the next one. The navdata velocity describes the motion of ~90 ms before (delay
// and low-pass), so it is applied at that time (the filter replays) and rotated into the world
// by the yaw estimated then.
//
// The camera is on a stabilised gimbal at the body origin (the Bebop's ~10 cm nose offset is not
// modelled): gimbal pitch and roll come from the requested pose, its yaw is the body's. A
// request is split into body yaw, gimbal pitch and gimbal roll by CaptureAnglesOf; the true
// camera at a capture is CameraPose(true position, true body yaw, the request's gimbal angles).
//
// Nothing is rendered and there are no obstacles: the caller renders images from the returned
// true camera poses and measures the returned true path against its scene. Frames: world z up,
// metres, body x forward, y left, z up; camera x right, y down, z forward. Times in int64 ns from
// 0 at the start. Deterministic: the same inputs and options (seed) give the same flight.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/control/cascaded_position_controller.h"
#include "mavis/fusion/attitude_filter.h"
#include "mavis/fusion/flow_kalman_filter.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/trajectory.h"
#include "mavis/sim/altimeter.h"
#include "mavis/sim/imu_model.h"
#include "mavis/sim/navdata_model.h"

namespace mavis::pipelines {

// A camera pose split into what flies it: the body's yaw and the gimbal's pitch (> 0 looks
// down) and roll, R_world_cam = Rz(yaw) Ry(pitch) Rx(roll) R_heading_cam with R_heading_cam the
// forward-looking camera (optical axis along body x, image x along body -y).
struct CaptureAngles {
  double body_yaw_rad = 0.0;
  double gimbal_pitch_rad = 0.0;
  double gimbal_roll_rad = 0.0;
};

// Straight down or up (pitch +-90 deg) the yaw takes the whole rotation about the vertical and
// the roll is 0, so CameraPose(p, CaptureAnglesOf(T)) == T for every T.
CaptureAngles CaptureAnglesOf(const SE3d& T_world_cam);
SE3d CameraPose(const Eigen::Vector3d& p_world, const CaptureAngles& angles);

struct PlanFlightEstimatorOptions {
  fusion::AttitudeFilterOptions ahrs = DefaultAhrsOptions();
  fusion::FlowKalmanFilterOptions kf = DefaultKfOptions();
  double navdata_velocity_sigma_mps = 0.05;  // per axis, per sample
  // The navdata velocity is the truth of velocity_delay_s ago, low-passed with
  // velocity_time_constant_s (sim/navdata_model.h): 40 ms + 50 ms at the model's defaults.
  double navdata_velocity_lag_s = 0.09;
  double altimeter_sigma_m = 0.1;
  // Complementary gain pulling the gyro-integrated yaw to the navdata yaw (the Bebop's
  // magnetometer-aided heading), 1/s; 0: gyro yaw only.
  double navdata_yaw_gain_per_s = 0.5;
  // The AHRS removes the vehicle's acceleration (the KF velocity's slope over this window) from
  // the specific force before its tilt correction.
  double acceleration_window_s = 0.1;

  static fusion::AttitudeFilterOptions DefaultAhrsOptions();
  static fusion::FlowKalmanFilterOptions DefaultKfOptions();
  void Check() const;
};

struct PlanFlightOptions {
  std::string vehicle_preset = "bebop2";  // sim::QuadrotorPreset
  double cruise_speed_mps = 1.0;
  double max_accel_mps2 = 0.5;
  // The reference stops at every vertex that turns by more than stop_turn_angle_rad (the legs
  // of a plan that climb over the model turn by 90 deg: no corner is cut there) and rounds the
  // gentler ones with corner_radius_m, which keeps cruise_speed^2 / radius below max_accel (a
  // rounded corner lowers the speed of its whole stretch to that bound) and cuts a 20 deg turn
  // by 3 cm.
  double stop_turn_angle_rad = 0.35;
  double corner_radius_m = 2.0;
  // Capture when the estimate is this close to the request (position, speed, yaw) for settle_s.
  double capture_tolerance_m = 0.15;
  double capture_max_speed_mps = 0.1;
  double capture_yaw_tolerance_rad = 0.05;
  double settle_s = 1.0;
  double capture_timeout_s = 20.0;  // after the reference's arrival
  // The body yaw at the start; empty: that of the first capture.
  std::optional<double> start_yaw_rad;
  double control_rate_hz = 25.0;      // PCMD rate
  double path_sample_rate_hz = 10.0;  // of the recorded true and estimated paths
  double max_duration_s = 0.0;        // simulated; 0: no limit beyond the capture timeouts

  // mass_kg, gravity_mps2, drag_n_per_mps and the thrust limits are set from the preset; the
  // tilt is capped at the preset's max_tilt_rad.
  control::CascadedPositionControllerOptions controller = DefaultControllerOptions();
  // The controller aims at the reference this far ahead (< 0: the preset's command latency).
  // The velocity and acceleration feed-forwards already lead: on the 6 m square of the test,
  // aiming 80 ms ahead (the latency) gave 0.087 m RMS between estimate and reference, 0 s gave
  // 0.056 m.
  double reference_lead_s = 0.0;
  double yaw_gain_per_s = 1.5;  // yaw-rate command per rad of (estimated) yaw error
  double max_yaw_rate_rad_s = 1.0;

  // The simulated sensors; their seeds are replaced by streams of `seed`.
  sim::ImuModelOptions imu;
  sim::NavdataModelOptions navdata;
  sim::AltimeterOptions altimeter = DefaultAltimeterOptions();
  PlanFlightEstimatorOptions estimator;
  std::uint64_t seed = 1;

  static control::CascadedPositionControllerOptions DefaultControllerOptions();
  static sim::AltimeterOptions DefaultAltimeterOptions();
  void Check() const;  // InvalidOptions naming the field (also an unknown preset)
};

enum class PlanFlightStatus {
  kOk,             // every capture taken, the end of the path reached
  kCaptureMissed,  // at least one capture not taken within capture_timeout_s
  kEndNotReached,  // the last vertex (after the last capture) not reached in time
  kTimeLimit,      // max_duration_s ran out
};
const char* PlanFlightStatusName(PlanFlightStatus status);

struct PlanCapture {
  int index = 0;   // into the requests
  int vertex = 0;  // of the polyline start + waypoints
  bool captured = false;
  Timestamp t_ns = 0;  // the capture (or the timeout)
  SE3d T_world_cam_requested;
  SE3d T_world_cam_true;          // render the image from this
  SE3d T_world_cam_estimated;     // what the vehicle believes
  double position_error_m = 0.0;  // true camera vs request
  double yaw_error_rad = 0.0;     // true body yaw vs request
  double estimated_position_error_m = 0.0;
  double wait_s = 0.0;  // from the reference's arrival to the capture
  std::string message;  // set when not captured
};

struct PlanFlightResult {
  PlanFlightStatus status = PlanFlightStatus::kOk;
  std::string message;
  std::vector<PlanCapture> captures;  // request order
  int num_captured = 0;
  Trajectory true_path;       // T_world_body at path_sample_rate_hz and at the end
  Trajectory estimated_path;  // the onboard estimate at the same times
  double duration_s = 0.0;    // simulated
  double length_m = 0.0;      // of the true path (control ticks)
  // True position against the reference at the same time (the commanded trajectory) and against
  // the polyline of the plan (the geometry the planner checked), over the control ticks.
  double tracking_rms_m = 0.0;
  double tracking_max_m = 0.0;
  double cross_track_rms_m = 0.0;
  double cross_track_max_m = 0.0;
  // The split of the tracking error: the estimate against the reference (what the controller
  // leaves) and the estimate against the truth (what the estimator adds).
  double control_rms_m = 0.0;
  double estimate_error_rms_m = 0.0;
  double estimate_error_max_m = 0.0;
  Eigen::Vector3d final_drift_world = Eigen::Vector3d::Zero();  // estimate - truth at the end
  double final_drift_m = 0.0;
  double final_yaw_drift_rad = 0.0;
  int velocity_updates_rejected = 0;  // navdata velocities the KF gated out
  int height_updates_rejected = 0;
  double wall_s = 0.0;
  double realtime_factor = 0.0;  // simulated s per wall s
};

// Where a flight starts: the vehicle hovering at rest at its true position and yaw, and what its
// onboard estimate believes there. A flight that continues an earlier one starts from that
// flight's last true state and its last estimate (ContinueFrom), so the estimator's drift carries
// over from leg to leg instead of being reset to the truth; the path starts at the estimate,
// because that is where the vehicle (and a planner on board) believes it is.
struct PlanFlightStart {
  Eigen::Vector3d p_world_true = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_world_estimated = Eigen::Vector3d::Zero();
  // Body yaw; empty: PlanFlightOptions::start_yaw_rad, else that of the first capture. An empty
  // estimated yaw is the true one.
  std::optional<double> yaw_true_rad;
  std::optional<double> yaw_estimated_rad;

  static PlanFlightStart At(const Eigen::Vector3d& p_world);  // the estimate is the truth
  static PlanFlightStart ContinueFrom(const PlanFlightResult& previous);  // its last samples
};

// Flies from start_world (hovering, at rest) along start_world + waypoints_world (a first
// waypoint equal to the start is skipped, as in NbvPlan::path_world) and captures at each pose of
// T_world_cams, in order; each must lie on a vertex of the polyline (within 1 mm) at or after the
// previous capture's. Throws InvalidOptions for bad options, no waypoints, a non-finite input or
// a capture that is not on a later vertex (naming it). Missed captures are reported in the
// result, not thrown.
PlanFlightResult FlyPlan(const Eigen::Vector3d& start_world,
                         const std::vector<Eigen::Vector3d>& waypoints_world,
                         const std::vector<SE3d>& T_world_cams, const PlanFlightOptions& options);

// The same from a start whose estimate may differ from the truth: the path starts at
// start.p_world_estimated, the vehicle at start.p_world_true.
PlanFlightResult FlyPlan(const PlanFlightStart& start,
                         const std::vector<Eigen::Vector3d>& waypoints_world,
                         const std::vector<SE3d>& T_world_cams, const PlanFlightOptions& options);

}  // namespace mavis::pipelines
