#pragma once

// The closed loop of thesis chapter 4: a simulated AR.Drone 2 (`ardrone2` preset) flown on its
// own forward-camera monocular SLAM, the drone-model EKF and the PID path follower, never on
// ground truth.
//
//   World ──navdata0 (200 Hz: v_heading, rpy, sonar altitude)──────────────► DroneEkf.AddNavdata
//         ──cam0 (640x360, 30 Hz, 75 ms late)──► SlamSystem ──T_map_body──► DroneEkf.AddSlamPose
//                                                   │                        (after the scale)
//                                                   └──rest snapshots──► ScaleEstimator (ML)
//                                                                           └► InitialiseScale
//   FlightPlan (take-off, init manoeuvre, path, landing) ─ReferencePath.Sample(t + delay)─┐
//   DroneEkf.Estimate(t) ──────────────────────────────────────────────► PathFollower ◄───┘
//         ─► ToyDroneSetpoint ─► sim::ToyDroneCommand ─► World.SendCommand, DroneEkf.SetCommand
//
// The initialisation manoeuvre (thesis-notes 2.5, tum_ardrone's PTAM start): after take-off the
// drone hovers while the SLAM takes its first keyframe, then flies a rectangle in the image plane
// (sideways, up, back, down) holding still at every corner. The sideways leg gives the parallax
// of the second keyframe; at every hold the mean SLAM position and the mean navdata-only EKF
// position of the last frames are a "rest snapshot", and every pair of snapshots is a pair of
// displacements (map units vs metres) for the closed-form ML scale estimator. Displacements
// between rest points do not depend on the navdata's velocity lag. Once the estimator is ready
// (ScaleEstimatorOptions::min_pairs) the EKF gets the scale and attaches the map at the next
// SLAM pose; the path starts after the manoeuvre's lap ends (more laps when the scale is not
// ready, up to init_max_laps).
//
// The true state is read from the World for the records (metrics, plots) and, with
// controller_on_truth, as the controller's input (the bound of what estimation costs).
// Deterministic in simulated time: the SLAM runs single-threaded and every source is seeded.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/control/path_follower.h"
#include "mavis/control/reference_path.h"
#include "mavis/fusion/drone_ekf.h"
#include "mavis/fusion/scale_estimator.h"
#include "mavis/geometry/so3.h"
#include "mavis/geometry/trajectory.h"
#include "mavis/pipelines/vo_flight.h"
#include "mavis/sim/scenario.h"
#include "mavis/slam/slam_options.h"

namespace mavis::pipelines {

enum class DronePathType { kHover, kSquare, kCircle, kDiamond };
const char* DronePathTypeName(DronePathType type);  // "hover", "square", "circle", "diamond"

// The path after the initialisation manoeuvre, centred at center_xy at the flight altitude. Its
// first point is the hover point where the manoeuvre is flown (square: the corner at
// (-side/2, -side/2) from the centre; diamond: the corner on -y; circle: centre + (radius, 0)).
struct DronePathOptions {
  DronePathType type = DronePathType::kSquare;
  Eigen::Vector2d center_xy = Eigen::Vector2d(0.0, -0.5);  // world; the hover point's xy
  double side_m = 2.0;                                     // square side
  double radius_m = 1.0;                                   // circle radius
  double half_diagonal_m = 1.0;  // diamond: corners at this distance from its centre
  int laps = 1;
  double hover_s = 60.0;                    // hover duration
  control::ReferencePathOptions reference;  // speed, acceleration, corner radius, holds
  void Check() const;
};

struct DroneInitOptions {
  double hover_s = 2.0;  // still before moving: the SLAM's first keyframe
  // The navdata-integrated side of a rest displacement is good to about a centimetre, so longer
  // legs give relatively better pairs (0.5 m x 0.4 m before; docs/drone_flight.md has the sweep).
  double sideways_m = 0.8;  // along body y (the image x): parallax for the second keyframe
  double vertical_m = 0.6;  // up: a second direction for the scale pairs
  double speed_mps = 0.3;   // along the manoeuvre's legs
  double hold_s = 1.2;      // still at every corner
  double snapshot_s = 0.6;  // the last part of each hold that is averaged into a snapshot
  int init_max_laps = 3;    // laps of the manoeuvre before giving up
  // The thesis' sigma_PTAM = 0.2 map units against sigma_IMU = 0.01 m weighs the SLAM as the
  // noisy side; averaged rest positions of a KLT-tracked SLAM are good to millimetres and the
  // navdata-integrated positions to a couple of centimetres, so the ratio is turned around.
  fusion::ScaleEstimatorOptions scale = DefaultScaleOptions();
  static fusion::ScaleEstimatorOptions DefaultScaleOptions();
  // 1-sigma given to the EKF with the scale: the estimator's own, floored at this fraction.
  double min_relative_scale_sigma = 0.01;
  // Attach the map where the first rest snapshot puts it (fusion::MapAnchor) rather than at the
  // estimate after the manoeuvre, which carries ~20 s more of navdata dead-reckoning drift.
  bool anchor_map = true;
  double anchor_sigma_m = 0.02;  // the snapshot's navdata position, per axis
  void Check() const;
};

struct DroneFlightOptions {
  std::string vehicle;      // empty: the first vehicle
  std::string camera;       // empty: the vehicle's first camera
  double altitude_m = 1.2;  // of the hover point and the path above the floor (world z)
  // The yaw held throughout is the vehicle's start yaw.
  double takeoff_speed_mps = 0.5;
  double landing_speed_mps = 0.4;
  double control_rate_hz = 25.0;
  DroneInitOptions init;
  DronePathOptions path;
  std::vector<TimeWindow> camera_blackouts;  // relative to the path's start: black frames
  fusion::DroneEkfOptions ekf = DefaultEkfOptions();
  control::PathFollowerOptions follower = control::ArDrone2PathFollowerOptions();
  slam::SlamOptions slam = DefaultSlamOptions();
  // SLAM poses are not given to the EKF below this estimated height: on the take-off pad and in
  // the last centimetres of a landing the forward camera looks at the floor from close up, far
  // from the map it built at flight height, and its poses jump (a landing without this pulled
  // the scale by 5 %). The EKF flies on navdata there.
  double min_slam_height_m = 0.3;
  bool controller_on_truth = false;  // the ground-truth bound: the follower sees the true state
  double abort_distance_m = 6.0;     // true distance from the hover point that ends the flight
  bool measure_clearance = true;     // min horizontal distance to the scene (8 rays per tick)

  static fusion::DroneEkfOptions DefaultEkfOptions();
  static slam::SlamOptions DefaultSlamOptions();
  void Check() const;
};

enum class FlightPhase { kTakeoff, kInitialise, kPath, kLanding, kDone };
const char* FlightPhaseName(FlightPhase phase);

// One control tick.
struct DroneFlightSample {
  Timestamp t_ns = 0;
  FlightPhase phase = FlightPhase::kTakeoff;
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero();  // the reference at t (not the look-ahead)
  Eigen::Vector3d p_est = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_est = Eigen::Vector3d::Zero();
  double yaw_est = 0.0;
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_true = Eigen::Vector3d::Zero();
  double yaw_true = 0.0;
  Eigen::Vector3d position_sigma = Eigen::Vector3d::Zero();
  control::ToyDroneSetpoint command;
  bool scale_known = false;
  bool map_attached = false;
  double scale = 0.0;  // EKF lambda, metres per map unit (0 before it is known)
  double scale_sigma = 0.0;
  bool camera_blackout = false;
  double clearance_m = -1.0;  // horizontal distance to the nearest surface (< 0: not measured)
  double control_ms = 0.0;    // EKF Estimate + follower
};

// One camera frame.
struct DroneFrameRecord {
  Timestamp t_ns = 0;        // exposure
  Timestamp arrival_ns = 0;  // delivery (after the camera latency)
  bool processed = false;    // given to the SLAM (frames before the manoeuvre are not)
  bool black = false;        // blackout
  std::string state;         // slam::ToString(TrackingState)
  bool pose_valid = false;
  Eigen::Vector3d p_map_body = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero();  // interpolated ground truth at t_ns
  std::string ekf_status;  // the SLAM update's status ("" when not offered)
  double slam_ms = 0.0;
  double ekf_ms = 0.0;  // AddSlamPose
  int num_inliers = 0;
  int num_keyframes = 0;
};

struct ScaleSnapshot {
  Timestamp t_ns = 0;  // end of its window (exposure times)
  SO3d R_world_map;    // estimated from the attitude estimate and the SLAM attitude
  Eigen::Vector3d p_map = Eigen::Vector3d::Zero();    // mean SLAM body position
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  // mean navdata-only EKF position
  int num_frames = 0;
};

struct DroneFlightResult {
  std::string scenario;
  std::string vehicle;
  std::string camera;
  std::string path_type;
  std::string plan;  // fusion::ToString(DelayPlan)
  bool controller_on_truth = false;
  std::vector<DroneFlightSample> samples;
  std::vector<DroneFrameRecord> frames;
  std::vector<ScaleSnapshot> snapshots;
  int scale_pairs_accepted = 0;
  int scale_pairs_rejected = 0;
  double ml_scale = 0.0;  // the estimator's value handed to the EKF
  double ml_scale_sigma = 0.0;
  Trajectory reference;                     // position at the control ticks, yaw of the reference
  Trajectory estimate;                      // T_world_body of the EKF at the control ticks
  Trajectory ground_truth;                  // T_world_body, ground-truth sensor (else the ticks)
  std::map<std::string, int> slam_states;   // frames by tracking state
  std::map<std::string, int> slam_updates;  // EKF SLAM updates by status
  std::map<std::string, int> navdata_updates;
  Timestamp start_ns = 0;
  Timestamp init_start_ns = -1;  // manoeuvre start
  Timestamp slam_init_ns = -1;   // first tracked frame (exposure time)
  Timestamp scale_init_ns = -1;  // InitialiseScale
  Timestamp path_start_ns = -1;
  Timestamp path_end_ns = -1;
  Timestamp landing_start_ns = -1;
  bool path_complete = false;
  bool landed = false;
  bool init_failed = false;
  bool aborted = false;
  std::string abort_reason;
  double simulated_s = 0.0;
  double wall_time_s = 0.0;
  double setup_time_s = 0.0;
  double world_ms = 0.0;  // sum over the flight: World.StepTo (physics, sensors, rendering)
  double slam_ms = 0.0;
  double ekf_ms = 0.0;
  double control_ms = 0.0;
};

// Flies the scenario's quadrotor (options.vehicle). Throws InvalidOptions for bad options, a
// vehicle that is not a commandable quadrotor, or one without a camera or navdata; UserError
// when the camera cannot render (no OpenGL).
DroneFlightResult RunDroneFlight(const sim::Scenario& scenario, const DroneFlightOptions& options,
                                 const FlightProgress& progress = {});

}  // namespace mavis::pipelines
