#pragma once

// The closed loop of thesis chapter 3: a simulated 50 g quadrotor flown on its own downward
// optical-flow estimate, never on ground truth.
//
//   World ──imu0──► AttitudeFilter (AHRS) ──R_world_body──┬─► FlowKalmanFilter.PredictImu
//         ──sonar0─────────────────────────────────────────┼─► FlowKalmanFilter.UpdateSonar
//         ──cam0──► FlowOdometry (gyro, sonar, AHRS tilt) ─┴─► v_heading ─Rz(yaw)─► UpdateVelocity
//   FlowKalmanFilter.Estimate + AHRS ─► WaypointSequencer ─► CascadedPositionController
//         ─► AttitudeThrustSetpoint ─► sim::AttitudeThrustCommand ─► World.SendCommand
//
// FlowNavigator is the onboard estimator (AHRS + VO + KF): it sees measurements only, so the
// same object runs on the World's stream (RunVoFlight) and on a recorded dataset
// (vo_dataset_run.h). RunVoFlight wires it to the World at the control rate in simulated time;
// the true state is read from the World for the records (metrics, plots) and nothing else.
//
// Frames: world W z up (gravity -z), body x forward, y left, z up; the heading frame is the body
// yawed into the horizontal plane. Times int64 ns (the World's clock). Deterministic: the same
// scenario and options give the same flight (timings aside).

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/control/cascaded_position_controller.h"
#include "mavis/control/waypoint_sequencer.h"
#include "mavis/fusion/attitude_filter.h"
#include "mavis/fusion/flow_kalman_filter.h"
#include "mavis/geometry/trajectory.h"
#include "mavis/sensors/calibration.h"
#include "mavis/sensors/measurement.h"
#include "mavis/sim/scenario.h"
#include "mavis/vo/flow_odometry.h"

namespace mavis::pipelines {

struct FlowNavigatorOptions {
  vo::FlowOdometryOptions vo = DefaultVoOptions();
  fusion::FlowKalmanFilterOptions kf = DefaultKfOptions();
  fusion::AttitudeFilterOptions ahrs = DefaultAhrsOptions();
  // The AHRS removes the vehicle's acceleration from the specific force (attitude_filter.h):
  // a multirotor's accelerometer sees thrust, not gravity, while it accelerates. The
  // acceleration is the difference of the filter's velocity over this window.
  bool ahrs_acceleration_from_filter = true;
  double acceleration_window_s = 0.1;
  // The VO covariance is that of the flow alone; the KF gets sqrt(diag) * scale, floored.
  double velocity_sigma_scale = 1.0;
  double min_velocity_sigma_mps = 0.01;
  bool vo_vertical_velocity = false;  // false: z from the sonar only
  double attitude_history_s = 1.0;    // AHRS poses kept to look up the attitude at a sample

  static vo::FlowOdometryOptions DefaultVoOptions();
  static fusion::FlowKalmanFilterOptions DefaultKfOptions();
  static fusion::AttitudeFilterOptions DefaultAhrsOptions();
  void Check() const;
};

// The navigation state the controller flies on.
struct NavigationEstimate {
  Timestamp t_ns = 0;  // the filter's time (its last IMU sample)
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  SO3d R_world_body;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_sigma_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_sigma_mps = Eigen::Vector3d::Zero();
  bool coasting = true;  // no VO velocity accepted lately
  double floor_offset_m = 0.0;
};

// What happened to one camera frame.
struct NavigatorFrame {
  Timestamp t_ns = 0;
  bool dropped = false;  // not given to the VO (camera blackout)
  vo::FlowStatus vo_status = vo::FlowStatus::kFirstFrame;
  std::string vo_message;
  double quality = 0.0;
  int num_tracks = 0;
  int num_inliers = 0;
  double height_m = 0.0;
  Timestamp t_velocity_ns = 0;  // middle of the frame interval: where v_world_vo applies
  Eigen::Vector3d v_world_vo = Eigen::Vector3d::Zero();  // VO velocity rotated to world
  Eigen::Vector3d sigma_mps = Eigen::Vector3d::Zero();   // what the KF was told
  std::optional<fusion::FilterStatus> kf_status;         // set when a velocity was offered
  double vo_ms = 0.0;                                    // FlowOdometry::Process
  double kf_ms = 0.0;  // AHRS + KF work since the previous frame (IMU, sonar, this update)
};

// Counts of what the inputs did, by status name (vo::ToString, fusion::ToString).
struct NavigatorCounts {
  std::map<std::string, int> vo_status;
  std::map<std::string, int> velocity_updates;
  std::map<std::string, int> sonar_updates;
  std::map<std::string, int> imu_predictions;
  int ahrs_rejected = 0;
  int frames = 0;
  int frames_dropped = 0;
  int floor_rebases = 0;
};

class FlowNavigator {
 public:
  // Throws InvalidOptions for bad options or a calibration without a camera model.
  FlowNavigator(const CameraCalibration& camera, const FlowNavigatorOptions& options = {});

  // Starts the AHRS and the filter at t_ns (at rest): position p_world, attitude R_world_body
  // (its yaw is kept; roll and pitch come from the first accelerometer sample when
  // level_from_accelerometer).
  void Initialise(Timestamp t_ns, const Eigen::Vector3d& p_world, const SO3d& R_world_body,
                  bool level_from_accelerometer = true);
  bool initialised() const { return initialised_; }

  // Inputs in arrival order. Sonar ranges and frames wait until the IMU has reached their
  // time (they need the attitude then); Process() handles those that are ready.
  void AddImu(const ImuSample& imu);
  void AddRange(const RangeSample& range);
  void AddFrame(const ImageFrame& frame, bool dropped = false);
  // Dispatches ImuSample, RangeSample and ImageFrame; other kinds are ignored.
  void Add(const Measurement& measurement);
  // Handles the waiting inputs the IMU has reached (all of them with flush); returns the frames.
  std::vector<NavigatorFrame> Process(bool flush = false);

  NavigationEstimate Estimate() const;
  // The estimate carried to t_ns >= Estimate().t_ns at constant velocity (what a controller
  // acting at t_ns uses).
  NavigationEstimate EstimateAt(Timestamp t_ns) const;
  const NavigatorCounts& counts() const { return counts_; }
  const FlowNavigatorOptions& options() const { return options_; }
  const vo::FlowOdometry& odometry() const { return odometry_; }
  const fusion::FlowKalmanFilter& filter() const { return kf_; }
  const fusion::AttitudeFilter& ahrs() const { return ahrs_; }

 private:
  struct Pending {
    Timestamp t_ns = 0;  // in the IMU clock
    bool is_frame = false;
    RangeSample range;
    ImageFrame frame;
    bool dropped = false;
  };

  SO3d AttitudeAt(Timestamp t_ns) const;
  std::optional<Eigen::Vector3d> FilterAcceleration() const;
  void HandleRange(const RangeSample& range);
  NavigatorFrame HandleFrame(const ImageFrame& frame, bool dropped);

  FlowNavigatorOptions options_;
  Timestamp camera_offset_ns_ = 0;
  vo::FlowOdometry odometry_;
  fusion::FlowKalmanFilter kf_;
  fusion::AttitudeFilter ahrs_;
  bool initialised_ = false;
  bool level_pending_ = false;
  Timestamp last_imu_ns_ = 0;
  bool has_imu_ = false;
  std::deque<std::pair<Timestamp, SO3d>> attitudes_;              // AHRS history
  std::deque<std::pair<Timestamp, Eigen::Vector3d>> velocities_;  // KF velocity history
  std::deque<Pending> pending_;                                   // time order
  std::vector<ImuSample> imu_since_frame_;
  std::vector<RangeSample> ranges_since_frame_;
  double kf_ms_since_frame_ = 0.0;
  NavigatorCounts counts_;
};

// ---------------------------------------------------------------------------------------------
// The flight.

enum class MissionType { kHover, kSquare, kLawnmower, kWaypoints };
const char* MissionTypeName(MissionType type);  // "hover", "square", "lawnmower", "waypoints"

// Where to fly (world frame; x, y in metres, altitude_m above the world origin's floor).
struct MissionOptions {
  MissionType type = MissionType::kHover;
  Eigen::Vector2d position_xy = Eigen::Vector2d::Zero();  // hover point / square centre /
                                                          // lawnmower corner
  double altitude_m = 1.0;
  double side_m = 1.0;  // square
  int laps = 1;
  double length_m = 2.0;  // lawnmower lanes along x
  double width_m = 1.0;   // across the lanes, along y
  double lane_spacing_m = 0.5;
  std::vector<Eigen::Vector3d> waypoints;  // waypoints mission, world
  double speed_mps = 0.5;                  // cruise speed (the position loop's speed limit)
  double yaw_rad = 0.0;
  double acceptance_radius_m = 0.10;
  double hold_time_s = 0.5;

  void Check() const;
  std::vector<control::Waypoint> Waypoints(double flight_duration_s) const;
};

// A time window [start_s, start_s + duration_s) relative to the flight's start.
struct TimeWindow {
  double start_s = 0.0;
  double duration_s = 0.0;
  bool Contains(double t_s) const { return t_s >= start_s && t_s < start_s + duration_s; }
};

struct VoFlightOptions {
  std::string vehicle;  // empty: the first vehicle
  std::string camera;   // empty: the vehicle's first camera
  MissionOptions mission;
  double control_rate_hz = 100.0;
  double settle_s = 0.0;  // hover metrics start here
  // End this long after the mission completes (< 0: fly the scenario's whole duration).
  double stop_after_complete_s = -1.0;
  std::vector<TimeWindow> camera_blackouts;  // frames in these windows are dropped
  FlowNavigatorOptions navigator;
  control::CascadedPositionControllerOptions controller;
  control::WaypointSequencerOptions sequencer;
  // Failsafe: once the filter has coasted (no VO velocity accepted) this long, the horizontal
  // position loop is dropped and the vehicle is held level at the commanded height (the sonar
  // still measures it) until VO velocities are accepted again: chasing a drifting IMU-only
  // estimate would fly it away. <= 0: never.
  double failsafe_after_coasting_s = 1.5;
  // Abort when the true position leaves the start by more than this (a runaway); <= 0: never.
  double abort_distance_m = 20.0;

  void Check() const;
};

// One control tick. Estimates are at the control time (EstimateAt); truth from the World.
struct FlightSample {
  Timestamp t_ns = 0;
  Eigen::Vector3d p_est = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_est = Eigen::Vector3d::Zero();
  SO3d R_est;
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_true = Eigen::Vector3d::Zero();
  SO3d R_true;
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero();
  int waypoint = 0;
  bool coasting = false;
  bool camera_blackout = false;
  bool failsafe = false;  // held level (failsafe_after_coasting_s)
  double controller_ms = 0.0;
};

struct WaypointReached {
  int index = 0;
  Timestamp t_ns = 0;
  Eigen::Vector3d p_waypoint = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero();  // where the vehicle really was
  Eigen::Vector3d p_est = Eigen::Vector3d::Zero();
};

struct VoFlightResult {
  std::string scenario;
  std::string vehicle;
  std::string camera;
  std::vector<control::Waypoint> waypoints;
  std::vector<FlightSample> samples;
  std::vector<NavigatorFrame> frames;
  std::vector<WaypointReached> reached;
  Trajectory estimate;      // T_world_body at the control ticks
  Trajectory ground_truth;  // T_world_body: the ground-truth sensor's samples, else the ticks
  NavigatorCounts counts;
  bool mission_complete = false;
  bool aborted = false;
  std::string abort_reason;
  Timestamp start_ns = 0;
  double simulated_s = 0.0;
  double wall_time_s = 0.0;
  double setup_time_s = 0.0;  // scene and World creation (part of wall_time_s)
};

// Called after every control tick with the simulated time done and the total.
using FlightProgress = std::function<void(Timestamp done_ns, Timestamp total_ns)>;

// Flies the scenario's quadrotor (options.vehicle) in closed loop for the scenario's duration.
// Throws InvalidOptions for bad options, a vehicle that is not a quadrotor, one that flies a
// reference trajectory, or one without a camera, an IMU or a sonar; UserError when the camera
// cannot render (no OpenGL).
VoFlightResult RunVoFlight(const sim::Scenario& scenario, const VoFlightOptions& options,
                           const FlightProgress& progress = {});
// The same in a given scene (e.g. the scenario's scene with its floor texture changed).
VoFlightResult RunVoFlight(const sim::Scenario& scenario, sim::Scene scene,
                           const VoFlightOptions& options, const FlightProgress& progress = {});

}  // namespace mavis::pipelines
