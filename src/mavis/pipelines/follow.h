#pragma once

// The target-following closed loop of thesis chapter 5: several ground robots, each with one
// camera, map together with one CoSlamSystem; the dynamic points on the moving target give its
// position, and one OrbitController per robot keeps it circling the target at a set range and a
// set angular spacing from its nearest neighbour.
//
//   World ──camN frames (one per robot, same rate)──► CoSlamSystem.ProcessImages
//     (start poses known: the map is in the metric world frame)
//        ├─ per camera T_world_cam ─► T_world_body estimate of each robot
//        └─ target KF (p, v)       ─► target estimate
//   per robot: OrbitController.Update(own estimate, target estimate, the others' estimates)
//        ─► UnicycleCommand ─► World.SendCommand
//
// One control tick per camera step (the robots' cameras share one rate). A robot drives only on
// estimates: its own pose (the last valid one, its speed from the last two), the target's and
// its neighbours' estimated positions. Before the map exists, without a valid own pose for more
// than pose_timeout_s, or without a target estimate, a robot stops (reported as the tick's
// `hold` reason). With controller_on_truth the controllers see the simulator's truth instead
// (the bound of what estimation costs). A camera stop event drops a robot's frames from then on
// (a broken camera): the run goes on and reports it.
//
// The truth is read from the World for the records and the metrics only. Deterministic in
// simulated time (CoSlamSystem is single-threaded and seeded, the World is seeded).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/control/orbit_controller.h"
#include "mavis/coslam/co_slam_frame.h"
#include "mavis/coslam/co_slam_options.h"
#include "mavis/coslam/image_front_end.h"
#include "mavis/geometry/trajectory.h"
#include "mavis/pipelines/vo_flight.h"
#include "mavis/sim/scenario.h"

namespace mavis::pipelines {

struct CameraStopEvent {
  std::string robot;     // vehicle name
  double start_s = 0.0;  // from the run's start; no frames from this robot afterwards
};

struct FollowOptions {
  std::vector<std::string> robots;  // empty: every ground robot with a camera (2-4)
  std::string target;               // empty: the first target
  control::OrbitControllerOptions orbit = DefaultOrbitOptions();
  coslam::CoSlamOptions coslam = DefaultCoSlamOptions();
  coslam::ImageFrontEndOptions front_end;
  bool controller_on_truth = false;
  double pose_timeout_s = 1.0;  // a robot without a valid own pose for longer stops
  double settle_s = 15.0;       // the metrics skip the approach before this time
  // The target error is measured on the ticks whose target estimate used more than this many
  // dynamic points (the "while > N dynamic points are seen").
  int min_target_points = 10;
  double speed_filter = 0.5;  // low-pass weight of the new speed from estimated positions
  std::vector<CameraStopEvent> camera_stops;

  static control::OrbitControllerOptions DefaultOrbitOptions();
  static coslam::CoSlamOptions DefaultCoSlamOptions();
  void Check() const;
};

// One control tick of one robot.
struct FollowRobotSample {
  bool pose_valid = false;  // the estimator gave this robot's camera a pose at this step
  std::string camera_state;
  Eigen::Vector3d p_est = Eigen::Vector3d::Zero();  // body (on the floor), estimate
  double yaw_est = 0.0;
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero();
  double yaw_true = 0.0;
  double range_true_m = 0.0;      // horizontal, body to the true target centre
  double range_est_m = 0.0;       // horizontal, estimated body to the target estimate
  double spacing_true_deg = 0.0;  // angle at the true target to the nearest neighbour (truth)
  bool target_in_view = false;    // the true target centre projects into the true camera image
  int num_dynamic_seen = 0;
  double v_cmd = 0.0;
  double omega_cmd = 0.0;
  std::string hold;  // why the robot stands still ("" while it drives)
  bool camera_stopped = false;
};

struct FollowSample {
  Timestamp t_ns = 0;  // the camera exposure of the step
  bool initialised = false;
  bool target_valid = false;
  bool target_measured = false;
  int target_points = 0;
  int num_dynamic = 0;
  Eigen::Vector3d target_est = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_vel_est = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_true = Eigen::Vector3d::Zero();  // the target mesh origin (its centre)
  std::vector<FollowRobotSample> robots;
  coslam::CoSlamTimings timings;
  double world_ms = 0.0;
  double control_ms = 0.0;
};

struct FollowResult {
  std::string scenario;
  std::vector<std::string> robots;
  std::string target;
  bool controller_on_truth = false;
  double desired_range_m = 0.0;
  double spacing_deg = 0.0;
  double settle_s = 0.0;
  int min_target_points = 0;
  int image_width = 0;
  int image_height = 0;
  std::vector<FollowSample> samples;
  std::vector<Trajectory> estimate;             // per robot T_world_body, valid steps
  std::vector<Trajectory> ground_truth;         // per robot T_world_body, every step
  Trajectory target_truth;                      // the target's pose per step
  std::vector<coslam::MapPointSummary> map;     // at the end
  std::vector<Eigen::Vector3d> dynamic_points;  // every certain dynamic point, all steps
  std::vector<std::string> events;              // camera stops, state changes (readable)
  Timestamp start_ns = 0;
  Timestamp init_ns = -1;
  double simulated_s = 0.0;
  double wall_time_s = 0.0;
  double setup_time_s = 0.0;
};

// Runs the loop. Throws InvalidOptions for bad options, a scenario without a target, fewer than
// two robots or a robot that is not a ground robot with a camera, robots whose cameras differ in
// rate; UserError when the cameras cannot render (no OpenGL).
FollowResult RunFollow(const sim::Scenario& scenario, const FollowOptions& options,
                       const FlightProgress& progress = {});

// The metrics of the targets.
struct FollowMetrics {
  std::string scenario;
  bool controller_on_truth = false;
  int num_robots = 0;
  double simulated_s = 0.0;
  double wall_time_s = 0.0;
  double init_s = -1.0;  // when the map was made (from the start); < 0: never
  double settle_s = 0.0;
  int ticks_after_settle = 0;
  // Target: horizontal distance of the estimate to the true centre, on the ticks after the
  // settle time whose estimate used > min_target_points dynamic points.
  int min_target_points = 0;
  int target_ticks = 0;
  double target_rms_m = 0.0;
  double target_rms_all_m = 0.0;  // every tick with a measured target (any point count)
  int target_ticks_all = 0;
  double target_valid_fraction = 0.0;  // ticks after settle with a target estimate
  // Orbit: true horizontal range minus the desired range, and the true angle to the nearest
  // neighbour minus the set spacing, over robots and ticks after settle.
  double desired_range_m = 0.0;
  double spacing_deg = 0.0;
  double range_rms_m = 0.0;
  double range_mean_m = 0.0;  // mean signed error
  double spacing_rms_deg = 0.0;
  double spacing_mean_deg = 0.0;
  double in_view_all_fraction = 0.0;     // ticks after settle with the target in every camera
  std::vector<double> in_view_fraction;  // per robot
  std::vector<double> ate_m;             // per robot, positions of its valid steps (no alignment)
  std::vector<double> tracked_fraction;  // per robot, steps with a valid pose
  double hold_fraction = 0.0;            // robot-ticks after settle standing still
  double step_ms_mean = 0.0;             // CoSlamSystem step (after the first)
  double step_ms_p90 = 0.0;
  double front_end_ms_mean = 0.0;
  double world_ms_mean = 0.0;
  int image_width = 0;
  int image_height = 0;
  std::vector<std::string> events;
};

FollowMetrics ComputeFollowMetrics(const FollowResult& result);
std::string FollowMetricsJson(const FollowMetrics& metrics);
// The terminal summary: every target with the measured value and whether it is met.
std::string FormatFollowSummary(const FollowMetrics& metrics);

// Writes the run folder (follow_run_folder.cc): robot<i>_estimate.tum, robot<i>_groundtruth.tum,
// target.csv, orbit.csv, map.ply, timing.csv, events.txt, metrics.json, scenario.yaml (a copy
// of scenario_file when not empty).
void WriteFollowRun(const std::filesystem::path& out, const FollowResult& result,
                    const FollowMetrics& metrics, const std::filesystem::path& scenario_file);

}  // namespace mavis::pipelines
