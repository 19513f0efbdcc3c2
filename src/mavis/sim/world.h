#pragma once

// World: the closed-loop simulator. It owns a Scene, its renderer and ray caster, the vehicles
// (quadrotors, ground robots, vehicles that follow a reference exactly), the sensors mounted on
// them and the moving targets, and advances them all together in simulated int64-ns time:
//
//   World world(std::move(scene), options);
//   while (world.time_ns() < end_ns) {
//     for (const WorldMeasurement& m : world.StepTo(world.time_ns() + period_ns)) estimator(m);
//     world.SendCommand(0, controller(estimate));           // takes effect after its latency
//   }
//
// Time. Every sensor samples on its own fixed-rate clock (SampleClock) from WorldOptions::
// start_ns. A sample is taken at its measurement time t (the mid-exposure time for a camera) and
// delivered at t + latency: StepTo(t_end) returns every measurement whose delivery time lies in
// (previous t_end, t_end] (the first call also returns those arriving at start_ns), in delivery
// order (ties: vehicle index, then sensor order of WorldMeasurement::sensor_index, then
// measurement time). So the stream does not depend on how the time is cut into steps. Vehicles
// are stepped on their own physics grids, which start at WorldOptions::start_ns (the start_ns of
// QuadrotorOptions / GroundRobotOptions is replaced by it); sampling between grid points never
// changes the flight (Quadrotor::AdvanceTo). A command sent between two StepTo calls is sent at
// time_ns().
//
// Cameras. A frame at t with motion blur or a rolling shutter needs the poses of [t - w, t + w]
// (w = half the exposure plus half the readout); it is rendered once the world has reached
// t + w, from a pose history the world keeps at every physics step, and delivered at
// t + latency (latency >= w is enforced, as a real frame cannot arrive before its exposure ends).
// Moving meshes (targets, vehicle bodies) are placed at t for the whole exposure. A camera sees
// every mesh, including the body mesh of its own vehicle: mount cameras outside it.
//
// Ground contact of quadrotors is against the scene itself: the floor under a vehicle is the
// first static surface (floor, table, step) hit by a ray cast straight down from 5 cm above the
// vehicle's height at its last physics step (at start: the z of T_world_body_initial, so put a
// vehicle that starts on a table at or above the table top), or QuadrotorOptions::floor_height_m
// where nothing is below. Moving meshes (targets, vehicle bodies, its own) are not ground: their
// poses are only updated at sample instants, and skipping them keeps vehicles independent.
// The range sensors of a vehicle (sonar, navdata altitude) do not see its own body mesh; they see
// every other mesh at its pose at the sample time.
//
// Deterministic: the same scene, options and command sequence give byte-identical measurements.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/sensors/calibration.h"
#include "mavis/sensors/measurement.h"
#include "mavis/sim/altimeter.h"
#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/ground_robot.h"
#include "mavis/sim/ground_truth_sampler.h"
#include "mavis/sim/imu_model.h"
#include "mavis/sim/kinematic_state.h"
#include "mavis/sim/moving_target.h"
#include "mavis/sim/navdata_model.h"
#include "mavis/sim/quadrotor.h"
#include "mavis/sim/quadrotor_commands.h"
#include "mavis/sim/quadrotor_params.h"
#include "mavis/sim/range_sensor.h"
#include "mavis/sim/ray_caster.h"
#include "mavis/sim/reference_trajectory.h"
#include "mavis/sim/scene.h"

namespace mavis::sim {

// A camera on a vehicle. The image of ImageFrame is grey (CV_8UC1) when outputs.grey, else
// colour (CV_8UC3 BGR); depth (CV_32FC1 z-depth, metres) comes in WorldMeasurement::depth when
// outputs.depth.
struct CameraMount {
  std::string name = "cam0";  // also the EuRoC folder name
  std::shared_ptr<const CameraModel> camera;
  SE3d T_body_cam;
  double rate_hz = 20.0;
  double latency_s = 0.0;  // mid-exposure to delivery; at least the half exposure/readout
  CameraRenderOptions render;
  RenderOutputs outputs;
  void Check() const;  // also: latency_s >= the window w below (InvalidOptions naming the camera)
  CameraCalibration calibration() const;  // for writers and estimators
  // w: half the exposure plus half the rolling-shutter readout, (height - 1) / 2 line delays. A
  // frame at t sees the motion of [t - w, t + w].
  Timestamp window_ns() const;
};

// The sensors of one vehicle; a missing optional is a sensor the vehicle does not carry.
// Sensor names (EuRoC folders): cameras by CameraMount::name, then "imu0", "sonar0",
// "altimeter0", "navdata0" and "state_groundtruth_estimate0".
struct SensorSuite {
  std::vector<CameraMount> cameras;
  std::optional<ImuModelOptions> imu;
  std::optional<RangeSensorOptions> sonar;
  std::optional<AltimeterOptions> altimeter;
  std::optional<NavdataModelOptions> navdata;
  std::optional<GroundTruthOptions> ground_truth;
  void Check() const;
};

enum class VehicleKind {
  kQuadrotor,    // Quadrotor dynamics and autopilot, flown by QuadrotorCommands
  kGroundRobot,  // unicycle GroundRobot, driven by UnicycleCommands
  kKinematic,    // moves exactly along `reference` (differential flatness), takes no commands
};

struct VehicleOptions {
  std::string name = "mav0";  // also the EuRoC top folder of its export
  VehicleKind kind = VehicleKind::kQuadrotor;
  QuadrotorParams quadrotor = ArDrone2();
  QuadrotorOptions quadrotor_options;
  GroundRobotParams ground_robot = IRobotCreate();
  GroundRobotOptions ground_robot_options;
  // kKinematic: the trajectory flown, time 0 at reference_start_ns (held before and after), its
  // state by StateFromTrajectory with quadrotor_options.gravity_mps2.
  // kQuadrotor with a reference: flown by the onboard controller as a TrajectoryCommand sent at
  // start (open-loop flights for datasets); without one, the vehicle waits for commands.
  std::shared_ptr<const ReferenceTrajectory> reference;
  Timestamp reference_start_ns = 0;
  // A mesh of the scene marked `moving` that rides with the vehicle at T_world_body * T_body_mesh
  // (other robots see it); empty for none.
  std::string mesh;
  SE3d T_body_mesh;
  SensorSuite sensors;
  void Check() const;
};

// A moving target: the scene mesh `mesh` (marked moving) is placed at MovingTarget::PoseAt(t).
struct TargetOptions {
  std::string name = "target";
  std::string mesh = "target";
  MovingTargetOptions motion;
  void Check() const;
};

struct WorldOptions {
  Timestamp start_ns = 0;
  // false: cameras produce no frames and no renderer is created (fast runs of the other
  // sensors, machines without OpenGL).
  bool render_images = true;
  GlRendererOptions renderer;
  std::vector<VehicleOptions> vehicles;
  std::vector<TargetOptions> targets;
  void Check() const;  // also: unique vehicle names, unique sensor names per vehicle
};

using VehicleCommand = std::variant<QuadrotorCommand, UnicycleCommand>;

// A measurement as the world delivers it: which vehicle and sensor produced it and when it
// arrived (measurement time + latency).
struct WorldMeasurement {
  int vehicle = 0;
  // Index into World::SensorNames(vehicle): the sensors the vehicle carries, cameras first (in
  // SensorSuite::cameras order, indexed even when render_images is false), then imu0, sonar0,
  // altimeter0, navdata0, ground truth.
  int sensor_index = 0;
  std::string sensor;  // "cam0", "imu0", "sonar0", ...
  Timestamp arrival_ns = 0;
  Measurement measurement;
  cv::Mat depth;   // camera frames with outputs.depth: CV_32FC1 metres, 0 = nothing seen
  cv::Mat colour;  // camera frames with both outputs.grey and outputs.colour: CV_8UC3 BGR
};

class World {
 public:
  // Takes the scene. Throws InvalidOptions for bad options or names that the scene lacks (a
  // target's or vehicle's mesh that is missing or not marked moving), and UserError when cameras
  // must render but no OpenGL context can be created (the message gives the reason).
  World(Scene scene, WorldOptions options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Sends a command to a vehicle at time_ns(); it acts after the vehicle's command latency.
  // Throws InvalidOptions for a kKinematic vehicle or a command of the wrong vehicle type.
  void SendCommand(int vehicle, VehicleCommand command);

  // Advances to t_ns (>= time_ns()) and returns the measurements delivered in
  // (time_ns() before the call, t_ns], in delivery order.
  std::vector<WorldMeasurement> StepTo(Timestamp t_ns);
  std::vector<WorldMeasurement> Step(Timestamp dt_ns) { return StepTo(time_ns() + dt_ns); }

  Timestamp time_ns() const { return now_ns_; }
  int num_vehicles() const;
  int num_targets() const;
  // Index of a vehicle by name; throws InvalidOptions naming the vehicles for an unknown one.
  int VehicleIndex(std::string_view name) const;
  const VehicleOptions& vehicle_options(int vehicle) const;
  // The names of the vehicle's sensors, by WorldMeasurement::sensor_index.
  std::vector<std::string> SensorNames(int vehicle) const;
  // The true motion of a vehicle's body at time_ns().
  KinematicState VehicleState(int vehicle) const;
  // The vehicle's dynamics, or null when it is of another kind.
  const Quadrotor* quadrotor(int vehicle) const;
  const GroundRobot* ground_robot(int vehicle) const;
  const TargetOptions& target_options(int target) const;
  SE3d TargetPose(int target, Timestamp t_ns) const;
  Eigen::Vector3d TargetVelocity(int target, Timestamp t_ns) const;
  // The scene with every moving mesh at its pose of the last rendered or sampled instant.
  const Scene& scene() const;
  const RayCaster& ray_caster() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Timestamp now_ns_ = 0;
};

}  // namespace mavis::sim
