#include "mavis/pipelines/drone_flight.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iterator>
#include <memory>
#include <numbers>
#include <optional>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/fusion/drone_model.h"
#include "mavis/pipelines/internal/flight_loop.h"
#include "mavis/sim/flight_controller.h"
#include "mavis/sim/world.h"
#include "mavis/slam/slam_system.h"

namespace mavis::pipelines {

namespace {

using internal::Clock;
using internal::InAnyWindow;
using internal::MillisecondsSince;
using sim::YawOf;

// One piece of the flight plan: a reference path flown from start_ns.
struct Leg {
  FlightPhase phase = FlightPhase::kTakeoff;
  control::ReferencePath path = control::HoverPath(Eigen::Vector3d::Zero(), 1.0);
  Timestamp start_ns = 0;
  bool snapshot = false;  // the end of its hold is a rest snapshot of the scale manoeuvre
  bool lap_end = false;   // the last leg of a manoeuvre lap
  Timestamp end_ns() const { return start_ns + FromSeconds(path.duration_s()); }
};

control::ReferencePath Move(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double speed_mps,
                            double hold_s, double yaw_rad) {
  if ((b - a).norm() < 1e-6) return control::HoverPath(b, std::max(hold_s, 0.1), yaw_rad);
  control::ReferencePathOptions o;
  o.speed_mps = speed_mps;
  o.max_accel_mps2 = std::min(0.4, 2.0 * speed_mps);
  o.end_hold_s = hold_s;
  o.yaw_rad = yaw_rad;
  return control::ReferencePath::FromWaypoints({a, b}, o);
}

control::ReferencePath BuildPath(const DronePathOptions& o, const Eigen::Vector3d& center,
                                 double yaw_rad) {
  control::ReferencePathOptions ro = o.reference;
  ro.yaw_rad = yaw_rad;
  switch (o.type) {
    case DronePathType::kHover:
      return control::HoverPath(center, o.hover_s, yaw_rad);
    case DronePathType::kSquare:
      return control::SquarePath(center, o.side_m, o.laps, ro);
    case DronePathType::kCircle:
      return control::ReferencePath::Circle(center, o.radius_m, o.laps, ro);
    case DronePathType::kDiamond:
      return control::DiamondPath(center, o.half_diagonal_m, o.laps, ro);
  }
  return control::HoverPath(center, o.hover_s, yaw_rad);
}

// An open rest snapshot: frames whose exposure lies in [begin, end] are averaged.
struct OpenSnapshot {
  Timestamp begin_ns = 0;
  Timestamp end_ns = 0;
  Eigen::Vector3d sum_map = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_world = Eigen::Vector3d::Zero();
  SO3d R_world_map;
  int n = 0;
};

void CheckFlyable(const sim::VehicleOptions& vehicle) {
  internal::CheckClosedLoopQuadrotor(vehicle);
  const std::string& name = vehicle.name;
  if (!vehicle.sensors.navdata) {
    throw InvalidOptions(fmt::format("vehicle '{}' has no navdata (the EKF's metric input)", name));
  }
}

}  // namespace

const char* DronePathTypeName(DronePathType type) {
  switch (type) {
    case DronePathType::kHover:
      return "hover";
    case DronePathType::kSquare:
      return "square";
    case DronePathType::kCircle:
      return "circle";
    case DronePathType::kDiamond:
      return "diamond";
  }
  return "unknown";
}

const char* FlightPhaseName(FlightPhase phase) {
  switch (phase) {
    case FlightPhase::kTakeoff:
      return "takeoff";
    case FlightPhase::kInitialise:
      return "initialise";
    case FlightPhase::kPath:
      return "path";
    case FlightPhase::kLanding:
      return "landing";
    case FlightPhase::kDone:
      return "done";
  }
  return "unknown";
}

void DronePathOptions::Check() const {
  if (!center_xy.allFinite()) throw InvalidOptions("path: non-finite center");
  MAVIS_CHECK_OPTION_GT(side_m, 0.0);
  MAVIS_CHECK_OPTION_GT(radius_m, 0.0);
  MAVIS_CHECK_OPTION_GT(half_diagonal_m, 0.0);
  MAVIS_CHECK_OPTION_GE(laps, 1);
  MAVIS_CHECK_OPTION_GT(hover_s, 0.0);
  reference.Check();
}

fusion::ScaleEstimatorOptions DroneInitOptions::DefaultScaleOptions() {
  fusion::ScaleEstimatorOptions o;
  o.sigma_slam = 0.01;
  o.sigma_metric = 0.02;
  return o;
}

void DroneInitOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(hover_s, 0.5);
  MAVIS_CHECK_OPTION_GT(speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(hold_s, 0.0);
  MAVIS_CHECK_OPTION_GT(snapshot_s, 0.0);
  MAVIS_CHECK_OPTION_LE(snapshot_s, hold_s);
  MAVIS_CHECK_OPTION_GE(init_max_laps, 1);
  MAVIS_CHECK_OPTION_GE(min_relative_scale_sigma, 0.0);
  MAVIS_CHECK_OPTION_GT(anchor_sigma_m, 0.0);
  if (!std::isfinite(sideways_m) || !std::isfinite(vertical_m) ||
      std::abs(sideways_m) + std::abs(vertical_m) < 0.1) {
    throw InvalidOptions(
        "init: the manoeuvre needs |sideways_m| + |vertical_m| >= 0.1 m of finite motion");
  }
  scale.Check();
}

fusion::DroneEkfOptions DroneFlightOptions::DefaultEkfOptions() {
  fusion::DroneEkfOptions o = fusion::ArDrone2EkfOptions();
  // The SLAM's map frame is its first keyframe's camera frame, not gravity-aligned.
  o.slam_map_gravity_aligned = false;
  o.plan = fusion::DelayPlan::kFrameThenDeadReckon;  // the thesis' final scheme
  return o;
}

slam::SlamOptions DroneFlightOptions::DefaultSlamOptions() {
  slam::SlamOptions o;
  o.mapping_thread = false;  // deterministic in simulated time
  // The EKF holds the Sim(3) of this one map: a fresh map would need a new attachment and scale,
  // so the flight keeps relocalising into the map it has (it flies on navdata meanwhile).
  o.reinit_after_lost_s = 0.0;
  return o;
}

void DroneFlightOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(altitude_m, 0.2);
  MAVIS_CHECK_OPTION_LE(altitude_m, 4.0);
  MAVIS_CHECK_OPTION_GT(takeoff_speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(landing_speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(control_rate_hz, 1.0);
  MAVIS_CHECK_OPTION_LE(control_rate_hz, 200.0);
  MAVIS_CHECK_OPTION_GE(abort_distance_m, 0.0);
  MAVIS_CHECK_OPTION_GE(min_slam_height_m, 0.0);
  internal::CheckTimeWindows(camera_blackouts, "camera blackout");
  init.Check();
  path.Check();
  ekf.Check();
  follower.Check();
  slam.Check();
}

DroneFlightResult RunDroneFlight(const sim::Scenario& scenario, const DroneFlightOptions& options,
                                 const FlightProgress& progress) {
  const Clock::time_point wall_start = Clock::now();
  options.Check();
  scenario.Check();
  const int v = internal::FindVehicle(scenario, options.vehicle);
  const sim::VehicleOptions& vehicle = scenario.world.vehicles[v];
  CheckFlyable(vehicle);
  const sim::CameraMount& mount = internal::FindMount(vehicle, options.camera);

  DroneFlightResult result;
  result.scenario = scenario.name;
  result.vehicle = vehicle.name;
  result.camera = mount.name;
  result.path_type = DronePathTypeName(options.path.type);
  result.plan = fusion::ToString(options.ekf.plan);
  result.controller_on_truth = options.controller_on_truth;
  const Timestamp start_ns = scenario.world.start_ns;
  const Timestamp end_ns = start_ns + scenario.duration_ns;
  result.start_ns = start_ns;

  sim::World world(sim::BuildScenarioScene(scenario), scenario.world);
  result.setup_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const internal::GroundTruthRecorder ground_truth(vehicle);
  const SE3d T_cam_body = mount.T_body_cam.inverse();

  // The plan's geometry: the path at the flight altitude, the hover point its first sample.
  const SE3d T_world_body0 = world.VehicleState(v).T_world_body;
  const Eigen::Vector3d p0 = T_world_body0.translation();
  const double yaw = YawOf(T_world_body0.rotation());
  const Eigen::Vector3d center(options.path.center_xy.x(), options.path.center_xy.y(),
                               options.altitude_m);
  const control::ReferencePath path = BuildPath(options.path, center, yaw);
  const Eigen::Vector3d hover = path.Sample(0.0).p_world;
  const Eigen::Vector3d side(-std::sin(yaw), std::cos(yaw), 0.0);  // body y
  const DroneInitOptions& io = options.init;
  const std::array<Eigen::Vector3d, 5> lap = {
      hover, hover + io.sideways_m * side,
      hover + io.sideways_m * side + Eigen::Vector3d(0, 0, io.vertical_m),
      hover + Eigen::Vector3d(0, 0, io.vertical_m), hover};

  // Legs are appended as the flight goes: the manoeuvre repeats until the scale is known.
  std::vector<Leg> legs;
  const auto append = [&](FlightPhase phase, control::ReferencePath p, bool snapshot = false,
                          bool lap_end = false) {
    const Timestamp t0 = legs.empty() ? start_ns : legs.back().end_ns();
    legs.push_back({phase, std::move(p), t0, snapshot, lap_end});
  };
  const Eigen::Vector3d climb_to(p0.x(), p0.y(), options.altitude_m);
  append(FlightPhase::kTakeoff, Move(p0, climb_to, options.takeoff_speed_mps, 0.5, yaw));
  if ((climb_to - hover).norm() > 0.05) {
    append(FlightPhase::kTakeoff, Move(climb_to, hover, io.speed_mps, 0.5, yaw));
  }
  const auto append_lap = [&]() {
    for (std::size_t k = 0; k + 1 < lap.size(); ++k) {
      append(FlightPhase::kInitialise, Move(lap[k], lap[k + 1], io.speed_mps, io.hold_s, yaw),
             /*snapshot=*/true);
    }
    // A short hover that lets the last snapshot's frames arrive before deciding.
    append(FlightPhase::kInitialise, control::HoverPath(hover, 0.5, yaw), false, /*lap_end=*/true);
  };
  append(FlightPhase::kInitialise, control::HoverPath(hover, io.hover_s, yaw), /*snapshot=*/true);
  append_lap();
  int laps_flown = 0;
  const double nominal_s = ToSeconds(legs.back().end_ns() - start_ns) + path.duration_s() +
                           options.altitude_m / options.landing_speed_mps + 2.0;
  const Timestamp total_ns = std::min(end_ns - start_ns, FromSeconds(nominal_s));

  fusion::DroneEkf ekf(options.ekf);
  fusion::ScaleEstimator scale_estimator(io.scale);
  slam::SlamSystem slam(mount.camera, options.slam);
  control::PathFollower follower(options.follower);
  const double lookahead_s = vehicle.quadrotor.command_latency_s;

  std::vector<ScaleSnapshot>& snapshots = result.snapshots;
  std::optional<OpenSnapshot> open;
  std::size_t leg_index = 0;
  const Timestamp period_ns = FromSeconds(1.0 / options.control_rate_hz);

  const auto close_snapshot = [&]() {
    if (!open) return;
    if (open->n >= 3) {
      ScaleSnapshot s{.t_ns = open->end_ns,
                      .R_world_map = open->R_world_map,
                      .p_map = open->sum_map / open->n,
                      .p_world = open->sum_world / open->n,
                      .num_frames = open->n};
      // A pair with every earlier snapshot: displacements between two rest points.
      for (const ScaleSnapshot& earlier : snapshots) {
        const Eigen::Vector3d x = s.R_world_map * (s.p_map - earlier.p_map);
        const Eigen::Vector3d y = s.p_world - earlier.p_world;
        const fusion::ScalePairResult r = scale_estimator.AddPair(x, y);
        if (r.status == fusion::ScalePairStatus::kAccepted) {
          ++result.scale_pairs_accepted;
        } else if (r.status != fusion::ScalePairStatus::kTooShort) {
          ++result.scale_pairs_rejected;
        }
      }
      snapshots.push_back(s);
    }
    open.reset();
  };

  for (Timestamp t = start_ns + period_ns; t <= end_ns; t += period_ns) {
    // The leg that holds t (the plan is extended at a lap's end).
    while (leg_index < legs.size() && t >= legs[leg_index].end_ns()) {
      const bool lap_done = legs[leg_index].lap_end;  // (legs may grow below)
      if (lap_done) {
        ++laps_flown;
        close_snapshot();
        if (scale_estimator.ready()) {
          const double lambda = scale_estimator.scale();
          const double sigma =
              std::max(scale_estimator.scale_sigma(), io.min_relative_scale_sigma * lambda);
          // The first rest snapshot anchors the map: its navdata position has drifted least.
          std::optional<fusion::MapAnchor> anchor;
          if (io.anchor_map && !snapshots.empty()) {
            anchor = fusion::MapAnchor{.p_world = snapshots.front().p_world,
                                       .p_map = snapshots.front().p_map,
                                       .sigma_m = io.anchor_sigma_m};
          }
          if (ekf.InitialiseScale(lambda, sigma, anchor) == fusion::FilterStatus::kAccepted) {
            result.ml_scale = lambda;
            result.ml_scale_sigma = sigma;
            result.scale_init_ns = t;
          }
        }
        if (ekf.scale_known()) {
          append(FlightPhase::kPath, path);
          append(FlightPhase::kLanding,
                 Move(path.Sample(path.duration_s()).p_world,
                      Eigen::Vector3d(path.Sample(path.duration_s()).p_world.x(),
                                      path.Sample(path.duration_s()).p_world.y(), 0.0),
                      options.landing_speed_mps, 1.0, yaw));
        } else if (laps_flown < io.init_max_laps) {
          append_lap();
        } else {
          result.init_failed = true;
          append(FlightPhase::kLanding, Move(hover, Eigen::Vector3d(hover.x(), hover.y(), 0.0),
                                             options.landing_speed_mps, 1.0, yaw));
        }
      }
      ++leg_index;
    }
    if (leg_index >= legs.size()) {
      if (legs.back().phase == FlightPhase::kLanding) result.landed = true;
      break;
    }
    const Leg& leg = legs[leg_index];
    const double tau = ToSeconds(t - leg.start_ns);
    if (leg.phase == FlightPhase::kInitialise && result.init_start_ns < 0) {
      result.init_start_ns = leg.start_ns;
    }
    if (leg.phase == FlightPhase::kPath && result.path_start_ns < 0) {
      result.path_start_ns = leg.start_ns;
    }
    if (leg.phase == FlightPhase::kLanding && result.landing_start_ns < 0) {
      result.landing_start_ns = leg.start_ns;
      if (result.path_start_ns >= 0) {
        result.path_end_ns = leg.start_ns;
        result.path_complete = true;
      }
    }
    // A snapshot window opens over the end of a snapshot leg's hold.
    if (leg.snapshot && !open && t >= leg.end_ns() - FromSeconds(io.snapshot_s)) {
      open.emplace();
      open->begin_ns = leg.end_ns() - FromSeconds(io.snapshot_s);
      open->end_ns = leg.end_ns();
    }
    // Frames of the window arrive one camera latency late: close once they are all in.
    if (open && t > open->end_ns + FromSeconds(mount.latency_s) + period_ns) close_snapshot();

    // Sensors.
    const Clock::time_point world_start = Clock::now();
    std::vector<sim::WorldMeasurement> measurements = world.StepTo(t);
    result.world_ms += MillisecondsSince(world_start);
    for (sim::WorldMeasurement& m : measurements) {
      if (m.vehicle != v || ground_truth.Record(m, result.ground_truth)) continue;
      if (const auto* nav = std::get_if<NavdataSample>(&m.measurement)) {
        const Clock::time_point s = Clock::now();
        if (!ekf.initialised()) {
          ekf.InitialiseFromNavdata(*nav, p0.head<2>());
        } else {
          const fusion::EkfUpdateResult r = ekf.AddNavdata(*nav, m.arrival_ns);
          ++result.navdata_updates[std::string(fusion::ToString(r.status))];
        }
        result.ekf_ms += MillisecondsSince(s);
      } else if (const auto* frame = std::get_if<ImageFrame>(&m.measurement)) {
        if (m.sensor != mount.name) continue;
        DroneFrameRecord rec;
        rec.t_ns = frame->t_ns;
        rec.arrival_ns = m.arrival_ns;
        // The SLAM starts with the manoeuvre: take-off frames would initialise it on the climb.
        if (result.init_start_ns < 0 || frame->t_ns < result.init_start_ns) {
          result.frames.push_back(rec);
          continue;
        }
        rec.processed = true;
        rec.black =
            result.path_start_ns >= 0 &&
            InAnyWindow(options.camera_blackouts, ToSeconds(frame->t_ns - result.path_start_ns));
        const cv::Mat image =
            rec.black ? cv::Mat::zeros(frame->image.size(), frame->image.type()) : frame->image;
        const Clock::time_point s = Clock::now();
        const slam::FrameResult fr = slam.ProcessFrame(frame->t_ns, image);
        rec.slam_ms = MillisecondsSince(s);
        result.slam_ms += rec.slam_ms;
        rec.state = std::string(slam::ToString(fr.state));
        ++result.slam_states[rec.state];
        rec.num_inliers = fr.health.num_inliers;
        rec.num_keyframes = fr.health.num_keyframes;
        rec.pose_valid = fr.pose_valid && (fr.state == slam::TrackingState::kTracking ||
                                           fr.state == slam::TrackingState::kRelocalised);
        if (rec.pose_valid && ekf.initialised()) {
          const SE3d T_map_body = fr.T_map_cam * T_cam_body;
          rec.p_map_body = T_map_body.translation();
          if (result.slam_init_ns < 0) result.slam_init_ns = frame->t_ns;
          if (open && frame->t_ns >= open->begin_ns && frame->t_ns <= open->end_ns) {
            const fusion::DroneEstimate e = ekf.Estimate(m.arrival_ns);
            open->sum_map += rec.p_map_body;
            open->sum_world += e.p_world();
            open->R_world_map = e.R_world_body() * T_map_body.rotation().inverse();
            ++open->n;
          }
          const bool too_low = ekf.Estimate(m.arrival_ns).p_world().z() < options.min_slam_height_m;
          if (ekf.scale_known() && too_low) {
            rec.ekf_status = "below_min_height";
            ++result.slam_updates[rec.ekf_status];
          } else if (ekf.scale_known()) {
            const Clock::time_point se = Clock::now();
            const fusion::EkfUpdateResult r = ekf.AddSlamPose(
                {.t_ns = frame->t_ns, .arrival_ns = m.arrival_ns, .T_map_body = T_map_body});
            rec.ekf_ms = MillisecondsSince(se);
            result.ekf_ms += rec.ekf_ms;
            rec.ekf_status = std::string(fusion::ToString(r.status));
            ++result.slam_updates[rec.ekf_status];
          }
        }
        result.frames.push_back(std::move(rec));
      }
    }

    // Control on the estimate (or the truth for the bound).
    const sim::KinematicState truth = world.VehicleState(v);
    const Clock::time_point control_start = Clock::now();
    DroneFlightSample s;
    s.t_ns = t;
    s.phase = leg.phase;
    const control::PathSample ref_now = leg.path.Sample(tau);
    s.p_ref = ref_now.p_world;
    s.p_true = truth.T_world_body.translation();
    s.v_true = truth.v_world;
    s.yaw_true = YawOf(truth.T_world_body.rotation());
    control::ToyDroneSetpoint command;
    if (ekf.initialised()) {
      const fusion::DroneEstimate e = ekf.Estimate(t);
      s.p_est = e.p_world();
      s.v_est = e.v_world();
      s.yaw_est = e.roll_pitch_yaw().z();
      s.position_sigma = e.position_covariance().diagonal().cwiseSqrt();
      s.scale_known = e.scale_known;
      s.map_attached = e.map_attached;
      if (e.scale_known && e.map_attached) {
        s.scale = e.scale();
        s.scale_sigma = e.scale_sigma();
      }
      control::VehicleState state{
          .t_ns = t, .p_world = s.p_est, .v_world = s.v_est, .R_world_body = e.R_world_body()};
      if (options.controller_on_truth) {
        state = {.t_ns = t,
                 .p_world = s.p_true,
                 .v_world = s.v_true,
                 .R_world_body = truth.T_world_body.rotation()};
      }
      // The command acts one command latency later: aim at the reference of that time.
      const control::PathFollowerOutput out =
          follower.Update(state, leg.path.Sample(tau + lookahead_s));
      command = out.command;
    }
    world.SendCommand(v,
                      sim::QuadrotorCommand(sim::ToyDroneCommand{.roll = command.roll,
                                                                 .pitch = command.pitch,
                                                                 .yaw_rate = command.yaw_rate,
                                                                 .vertical_speed = command.gaz}));
    if (ekf.initialised()) {
      ekf.SetCommand(t, {.roll = command.roll,
                         .pitch = command.pitch,
                         .yaw_rate = command.yaw_rate,
                         .gaz = command.gaz});
    }
    s.control_ms = MillisecondsSince(control_start);
    result.control_ms += s.control_ms;
    s.command = command;
    s.camera_blackout = result.path_start_ns >= 0 &&
                        InAnyWindow(options.camera_blackouts, ToSeconds(t - result.path_start_ns));
    if (options.measure_clearance) {
      double clearance = 1e9;
      for (int k = 0; k < 8; ++k) {
        const double a = k * std::numbers::pi / 4.0;
        const auto hit =
            world.ray_caster().Cast(s.p_true, Eigen::Vector3d(std::cos(a), std::sin(a), 0), 20.0);
        if (hit) clearance = std::min(clearance, hit->distance_m);
      }
      s.clearance_m = clearance < 1e9 ? clearance : -1.0;
    }
    result.samples.push_back(s);
    result.reference.push_back({t, SE3d(SO3d::RotZ(ref_now.yaw_rad), ref_now.p_world)});
    result.estimate.push_back(
        {t, SE3d(fusion::RotationFromRollPitchYaw(0.0, 0.0, s.yaw_est), s.p_est)});
    ground_truth.RecordTick(t, truth, result.ground_truth);
    result.simulated_s = ToSeconds(t - start_ns);
    if (progress) progress(std::min(t - start_ns, total_ns), total_ns);

    if (options.abort_distance_m > 0.0 && (s.p_true - hover).norm() > options.abort_distance_m) {
      result.aborted = true;
      result.abort_reason = fmt::format("{:.1f} m from the hover point at {:.2f} s: runaway",
                                        (s.p_true - hover).norm(), result.simulated_s);
      break;
    }
  }

  // Ground truth at the frame times, for the records.
  const Trajectory& gt = result.ground_truth;
  for (DroneFrameRecord& f : result.frames) {
    auto it = std::lower_bound(gt.begin(), gt.end(), f.t_ns,
                               [](const StampedPose& p, Timestamp t) { return p.t_ns < t; });
    if (it == gt.end()) {
      if (!gt.empty()) f.p_true = gt.back().T_world_x.translation();
    } else if (it == gt.begin() || it->t_ns == f.t_ns) {
      f.p_true = it->T_world_x.translation();
    } else {
      const auto prev = std::prev(it);
      const double w = ToSeconds(f.t_ns - prev->t_ns) / ToSeconds(it->t_ns - prev->t_ns);
      f.p_true = (1.0 - w) * prev->T_world_x.translation() + w * it->T_world_x.translation();
    }
  }
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  spdlog::debug("RunDroneFlight: {:.1f} simulated s in {:.1f} s", result.simulated_s,
                result.wall_time_s);
  return result;
}

}  // namespace mavis::pipelines
