#include "mavis/pipelines/follow.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/coslam/co_slam_system.h"
#include "mavis/sim/world.h"

namespace mavis::pipelines {

namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double YawOf(const SO3d& R) {
  const Eigen::Matrix3d m = R.matrix();
  return std::atan2(m(1, 0), m(0, 0));
}

// Truth between two recorded instants: positions linearly, rotations by slerp (the records are
// 10 ms apart with a ground-truth sensor, one control tick without).
SE3d Interpolate(const Trajectory& trajectory, Timestamp t_ns) {
  if (trajectory.empty()) return SE3d();
  auto it = std::lower_bound(trajectory.begin(), trajectory.end(), t_ns,
                             [](const StampedPose& p, Timestamp t) { return p.t_ns < t; });
  if (it == trajectory.end()) return trajectory.back().T_world_x;
  if (it == trajectory.begin() || it->t_ns == t_ns) return it->T_world_x;
  const StampedPose& a = *std::prev(it);
  const StampedPose& b = *it;
  const double w = ToSeconds(t_ns - a.t_ns) / ToSeconds(b.t_ns - a.t_ns);
  const Eigen::Quaterniond q =
      a.T_world_x.rotation().quaternion().slerp(w, b.T_world_x.rotation().quaternion());
  return SE3d(q, (1.0 - w) * a.T_world_x.translation() + w * b.T_world_x.translation());
}

double AngleDeg(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double n = a.norm() * b.norm();
  if (n <= 1e-12) return 0.0;
  return std::acos(std::clamp(a.dot(b) / n, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

struct RobotRuntime {
  int vehicle = 0;
  const sim::CameraMount* mount = nullptr;
  SE3d T_cam_body;
  std::optional<Timestamp> stop_ns;  // camera stop event
  bool stop_reported = false;
  // The last valid estimate and the speed from the last two.
  bool has_estimate = false;
  Timestamp estimate_ns = 0;
  SE3d T_world_body_est;
  double speed_est = 0.0;
  Timestamp last_control_ns = -1;
  std::string last_state;
  std::unique_ptr<control::OrbitController> controller;
};

}  // namespace

control::OrbitControllerOptions FollowOptions::DefaultOrbitOptions() {
  control::OrbitControllerOptions o;
  o.set_range_m = 1.8;
  o.spacing_deg = 40.0;
  // A 90 deg-wide side camera keeps the target in view within +-25 deg of its axis.
  o.half_fov_deg = 25.0;
  o.nominal_speed = 0.25;
  o.max_speed = 0.35;
  o.min_speed = 0.15;
  // Issue 9: the target's velocity is fed forward (the controller's default), through a 2 s
  // low-pass and capped at 0.06 m/s, because the estimate's velocity (its KF) jitters and jumps
  // with the point set. The other gains stay the thesis': on arena_orbit a stiffer range loop
  // (range_gain 2, with or without the feed-forward) changed the robots' motion enough to break
  // the map (ATE 2-4 m, 4 runs), and the faster spacing rule (full speed at 20 deg, from the
  // angle) gave 1.2 deg spacing but 0.23 m range RMS. Raise the cap for a faster target.
  o.target_velocity_filter_s = 2.0;
  o.max_target_speed_feedforward = 0.06;
  return o;
}

coslam::CoSlamOptions FollowOptions::DefaultCoSlamOptions() {
  coslam::CoSlamOptions o;
  // A robot's camera loses a frame now and then (a stop event, a dropped frame): a few missing
  // steps are not yet "lost".
  o.max_missing_frames = 3;
  // The target at 1.5-2 m fills a good part of the image; a handful of certain dynamic points
  // suffices for a position, the metric counts only steps with more.
  o.target.min_points = 3;
  return o;
}

void FollowOptions::Check() const {
  orbit.Check();
  coslam.Check();
  MAVIS_CHECK_OPTION_GT(pose_timeout_s, 0.0);
  MAVIS_CHECK_OPTION_GE(settle_s, 0.0);
  MAVIS_CHECK_OPTION_GE(min_target_points, 0);
  MAVIS_CHECK_OPTION_GT(speed_filter, 0.0);
  MAVIS_CHECK_OPTION_LE(speed_filter, 1.0);
  for (const CameraStopEvent& e : camera_stops) {
    if (!(e.start_s >= 0.0) || !std::isfinite(e.start_s)) {
      throw InvalidOptions(
          fmt::format("camera stop of '{}' at {} s: start must be >= 0", e.robot, e.start_s));
    }
  }
}

FollowResult RunFollow(const sim::Scenario& scenario, const FollowOptions& options,
                       const FlightProgress& progress) {
  const Clock::time_point wall_start = Clock::now();
  options.Check();
  scenario.Check();
  const sim::WorldOptions& wo = scenario.world;
  if (wo.targets.empty()) {
    throw InvalidOptions(fmt::format(
        "scenario '{}' has no moving target to follow (add a `targets:` entry)", scenario.name));
  }
  int target_index = 0;
  if (!options.target.empty()) {
    target_index = -1;
    for (std::size_t i = 0; i < wo.targets.size(); ++i) {
      if (wo.targets[i].name == options.target) target_index = static_cast<int>(i);
    }
    if (target_index < 0) {
      throw InvalidOptions(fmt::format("the scenario has no target '{}'", options.target));
    }
  }

  // The robots: named ones, or every ground robot with a camera.
  std::vector<int> vehicles;
  if (options.robots.empty()) {
    for (std::size_t i = 0; i < wo.vehicles.size(); ++i) {
      if (wo.vehicles[i].kind == sim::VehicleKind::kGroundRobot &&
          !wo.vehicles[i].sensors.cameras.empty()) {
        vehicles.push_back(static_cast<int>(i));
      }
    }
  } else {
    for (const std::string& name : options.robots) {
      int found = -1;
      for (std::size_t i = 0; i < wo.vehicles.size(); ++i) {
        if (wo.vehicles[i].name == name) found = static_cast<int>(i);
      }
      if (found < 0) throw InvalidOptions(fmt::format("the scenario has no vehicle '{}'", name));
      vehicles.push_back(found);
    }
  }
  if (vehicles.size() < 2 || vehicles.size() > 4) {
    throw InvalidOptions(fmt::format(
        "following needs 2-4 ground robots with a camera; the scenario gives {}", vehicles.size()));
  }
  std::vector<RobotRuntime> robots(vehicles.size());
  std::vector<std::shared_ptr<const CameraModel>> cameras;
  for (std::size_t r = 0; r < vehicles.size(); ++r) {
    const sim::VehicleOptions& v = wo.vehicles[vehicles[r]];
    if (v.kind != sim::VehicleKind::kGroundRobot) {
      throw InvalidOptions(fmt::format("vehicle '{}' is not a ground robot", v.name));
    }
    if (v.sensors.cameras.empty()) {
      throw InvalidOptions(fmt::format("robot '{}' has no camera", v.name));
    }
    robots[r].vehicle = vehicles[r];
    robots[r].mount = &v.sensors.cameras.front();
    robots[r].T_cam_body = robots[r].mount->T_body_cam.inverse();
    robots[r].controller = std::make_unique<control::OrbitController>(options.orbit);
    cameras.push_back(robots[r].mount->camera);
    if (std::abs(robots[r].mount->rate_hz - robots[0].mount->rate_hz) > 1e-9) {
      throw InvalidOptions(fmt::format(
          "robot '{}' has a {} Hz camera, robot '{}' a {} Hz one: the cameras must share a rate",
          v.name, robots[r].mount->rate_hz, wo.vehicles[vehicles[0]].name,
          robots[0].mount->rate_hz));
    }
  }
  for (const CameraStopEvent& e : options.camera_stops) {
    bool found = false;
    for (std::size_t r = 0; r < robots.size(); ++r) {
      if (wo.vehicles[robots[r].vehicle].name == e.robot) {
        robots[r].stop_ns = wo.start_ns + FromSeconds(e.start_s);
        found = true;
      }
    }
    if (!found) {
      throw InvalidOptions(fmt::format("camera stop: '{}' is not one of the robots", e.robot));
    }
  }

  FollowResult result;
  result.scenario = scenario.name;
  result.target = wo.targets[target_index].name;
  result.controller_on_truth = options.controller_on_truth;
  result.desired_range_m = options.orbit.DesiredRange();
  result.spacing_deg = options.orbit.spacing_deg;
  result.settle_s = options.settle_s;
  result.min_target_points = options.min_target_points;
  result.image_width = cameras[0]->width();
  result.image_height = cameras[0]->height();
  for (const RobotRuntime& r : robots) result.robots.push_back(wo.vehicles[r.vehicle].name);
  result.estimate.resize(robots.size());
  result.ground_truth.resize(robots.size());
  const Timestamp start_ns = wo.start_ns;
  const Timestamp end_ns = start_ns + scenario.duration_ns;
  result.start_ns = start_ns;

  sim::World world(sim::BuildScenarioScene(scenario), wo);
  coslam::CoSlamSystem system(cameras, options.coslam, options.front_end);
  {
    std::vector<std::optional<SE3d>> start;
    for (const RobotRuntime& r : robots) {
      start.emplace_back(world.VehicleState(r.vehicle).T_world_body * r.mount->T_body_cam);
    }
    system.SetKnownStartPoses(start);
  }
  result.setup_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();

  // The world advances in camera periods; frames of one exposure are one estimator step.
  const Timestamp period_ns = FromSeconds(1.0 / robots[0].mount->rate_hz);
  std::map<Timestamp, std::vector<cv::Mat>> pending;
  std::vector<Trajectory> truth_log(robots.size());  // fine truth for the metrics
  const auto log_truth = [&]() {
    for (std::size_t r = 0; r < robots.size(); ++r) {
      const sim::KinematicState s = world.VehicleState(robots[r].vehicle);
      if (truth_log[r].empty() || truth_log[r].back().t_ns < world.time_ns()) {
        truth_log[r].push_back({world.time_ns(), s.T_world_body});
      }
    }
  };
  log_truth();
  double world_ms = 0.0;

  for (Timestamp t = start_ns + period_ns; t <= end_ns; t += period_ns) {
    const Clock::time_point world_start = Clock::now();
    // Finer world steps between control ticks give the metrics a finer truth.
    const Timestamp sub_ns = period_ns / 5;
    std::vector<sim::WorldMeasurement> measurements;
    for (Timestamp ts = world.time_ns() + sub_ns; ts < t; ts += sub_ns) {
      std::vector<sim::WorldMeasurement> m = world.StepTo(ts);
      std::move(m.begin(), m.end(), std::back_inserter(measurements));
      log_truth();
    }
    {
      std::vector<sim::WorldMeasurement> m = world.StepTo(t);
      std::move(m.begin(), m.end(), std::back_inserter(measurements));
      log_truth();
    }
    world_ms += MillisecondsSince(world_start);
    for (sim::WorldMeasurement& m : measurements) {
      const auto* frame = std::get_if<ImageFrame>(&m.measurement);
      if (frame == nullptr) continue;
      for (std::size_t r = 0; r < robots.size(); ++r) {
        if (m.vehicle != robots[r].vehicle || m.sensor != robots[r].mount->name) continue;
        std::vector<cv::Mat>& images = pending[frame->t_ns];
        images.resize(robots.size());
        const bool stopped = robots[r].stop_ns && frame->t_ns >= *robots[r].stop_ns;
        if (stopped && !robots[r].stop_reported) {
          result.events.push_back(fmt::format("{:.2f} s: {}: camera stopped (no more frames)",
                                              ToSeconds(frame->t_ns - start_ns), result.robots[r]));
          robots[r].stop_reported = true;
        }
        if (!stopped) images[r] = frame->image;
      }
    }
    if (pending.empty()) continue;

    // Every exposure delivered so far, oldest first; the controllers act on the newest.
    std::optional<coslam::CoSlamStep> step;
    Timestamp step_ns = 0;
    double step_world_ms = world_ms;
    world_ms = 0.0;
    for (auto& [t_exp, images] : pending) {
      images.resize(robots.size());
      step = system.ProcessImages(t_exp, images);
      step_ns = t_exp;
      FollowSample s;
      s.t_ns = t_exp;
      s.initialised = step->initialised;
      s.timings = step->timings;
      s.world_ms = step_world_ms;
      step_world_ms = 0.0;
      s.target_valid = step->target.valid;
      s.target_measured = step->target.measured;
      s.target_points = step->target.num_points;
      s.num_dynamic = static_cast<int>(step->dynamic_points.size());
      s.target_est = step->target.p_world;
      s.target_vel_est = step->target.v_world;
      const SE3d T_world_target = world.TargetPose(target_index, t_exp);
      s.target_true = T_world_target.translation();
      result.target_truth.push_back({t_exp, T_world_target});
      if (step->initialised && result.init_ns < 0) {
        result.init_ns = t_exp;
        result.events.push_back(
            fmt::format("{:.2f} s: map initialised", ToSeconds(t_exp - start_ns)));
      }
      for (const coslam::DynamicPoint& d : step->dynamic_points) {
        result.dynamic_points.push_back(d.p_world);
      }
      for (std::size_t r = 0; r < robots.size(); ++r) {
        RobotRuntime& rt = robots[r];
        const coslam::CameraResult& cam = step->cameras[r];
        FollowRobotSample rs;
        rs.camera_state = std::string(coslam::ToString(cam.state));
        if (rs.camera_state != rt.last_state) {
          std::string why = cam.reason;
          if (cam.health.placed_from >= 0 &&
              cam.health.placed_from < static_cast<int>(result.robots.size())) {
            why = "placed from " + result.robots[cam.health.placed_from] + "'s view";
          }
          result.events.push_back(
              fmt::format("{:.2f} s: {}: camera {}{}", ToSeconds(t_exp - start_ns),
                          result.robots[r], rs.camera_state, why.empty() ? "" : " (" + why + ")"));
          rt.last_state = rs.camera_state;
        }
        rs.camera_stopped = rt.stop_ns && t_exp >= *rt.stop_ns;
        rs.num_dynamic_seen = cam.health.num_dynamic;
        rs.pose_valid = cam.pose_valid && cam.state == coslam::CameraState::kTracking;
        if (rs.pose_valid) {
          const SE3d T_world_body = cam.T_world_cam * rt.T_cam_body;
          if (rt.has_estimate && t_exp > rt.estimate_ns) {
            const Eigen::Vector3d dp =
                T_world_body.translation() - rt.T_world_body_est.translation();
            const double yaw = YawOf(T_world_body.rotation());
            const double v = (dp.x() * std::cos(yaw) + dp.y() * std::sin(yaw)) /
                             ToSeconds(t_exp - rt.estimate_ns);
            rt.speed_est = (1.0 - options.speed_filter) * rt.speed_est + options.speed_filter * v;
          }
          rt.has_estimate = true;
          rt.estimate_ns = t_exp;
          rt.T_world_body_est = T_world_body;
          result.estimate[r].push_back({t_exp, T_world_body});
        }
        rs.p_est = rt.T_world_body_est.translation();
        rs.yaw_est = YawOf(rt.T_world_body_est.rotation());
        const SE3d T_world_body_true = Interpolate(truth_log[r], t_exp);
        result.ground_truth[r].push_back({t_exp, T_world_body_true});
        rs.p_true = T_world_body_true.translation();
        rs.yaw_true = YawOf(T_world_body_true.rotation());
        rs.range_true_m = (s.target_true - rs.p_true).head<2>().norm();
        rs.range_est_m = (s.target_est - rs.p_est).head<2>().norm();
        const SE3d T_cam_world_true = (T_world_body_true * rt.mount->T_body_cam).inverse();
        Eigen::Vector2d uv;
        rs.target_in_view =
            cameras[r]->Project(T_cam_world_true * s.target_true, &uv) && cameras[r]->InImage(uv);
        s.robots.push_back(rs);
      }
      // True spacing: the angle at the true target to each robot's nearest neighbour (truth).
      for (std::size_t r = 0; r < robots.size(); ++r) {
        double best = 1e18;
        int nn = -1;
        for (std::size_t q = 0; q < robots.size(); ++q) {
          if (q == r) continue;
          const double d = (s.robots[q].p_true - s.robots[r].p_true).head<2>().norm();
          if (d < best) {
            best = d;
            nn = static_cast<int>(q);
          }
        }
        if (nn >= 0) {
          s.robots[r].spacing_true_deg = AngleDeg((s.robots[r].p_true - s.target_true).head<2>(),
                                                  (s.robots[nn].p_true - s.target_true).head<2>());
        }
      }
      result.samples.push_back(std::move(s));
    }
    pending.clear();

    // Control on the newest step: estimates only (or the truth for the bound).
    const Clock::time_point control_start = Clock::now();
    FollowSample& s = result.samples.back();
    const Timestamp now = world.time_ns();
    for (std::size_t r = 0; r < robots.size(); ++r) {
      RobotRuntime& rt = robots[r];
      FollowRobotSample& rs = s.robots[r];
      control::OrbitRobotState state;
      Eigen::Vector2d p_target;
      Eigen::Vector2d v_target = Eigen::Vector2d::Zero();
      std::vector<Eigen::Vector2d> neighbours;
      if (options.controller_on_truth) {
        const sim::KinematicState truth = world.VehicleState(rt.vehicle);
        state.p_world = truth.T_world_body.translation().head<2>();
        state.yaw_rad = YawOf(truth.T_world_body.rotation());
        state.speed_mps = truth.v_world.head<2>().norm();
        p_target = world.TargetPose(target_index, now).translation().head<2>();
        v_target = world.TargetVelocity(target_index, now).head<2>();
        for (std::size_t q = 0; q < robots.size(); ++q) {
          if (q == r) continue;
          neighbours.push_back(
              world.VehicleState(robots[q].vehicle).T_world_body.translation().head<2>());
        }
      } else {
        if (!s.initialised) {
          rs.hold = "no map yet";
        } else if (!rt.has_estimate ||
                   ToSeconds(step_ns - rt.estimate_ns) > options.pose_timeout_s) {
          rs.hold = "no own pose";
        } else if (!s.target_valid) {
          rs.hold = "no target estimate";
        }
        state.p_world = rt.T_world_body_est.translation().head<2>();
        state.yaw_rad = YawOf(rt.T_world_body_est.rotation());
        state.speed_mps = rt.speed_est;
        p_target = s.target_est.head<2>();
        v_target = s.target_vel_est.head<2>();
        for (std::size_t q = 0; q < robots.size(); ++q) {
          if (q == r || !robots[q].has_estimate) continue;
          neighbours.push_back(robots[q].T_world_body_est.translation().head<2>());
        }
      }
      sim::UnicycleCommand command;
      if (rs.hold.empty()) {
        const double dt =
            rt.last_control_ns >= 0 ? ToSeconds(now - rt.last_control_ns) : ToSeconds(period_ns);
        const control::OrbitCommand c =
            rt.controller->Update(state, p_target, neighbours, dt, v_target);
        rt.last_control_ns = now;
        if (c.status != control::OrbitStatus::kOk) {
          rs.hold = "controller: invalid input";
        } else {
          command = {.v_mps = c.v_mps, .omega_rad_s = c.omega_radps};
        }
      } else {
        // Standing still: the next update starts from rest, not from stale differences.
        rt.controller->Reset();
        rt.last_control_ns = -1;
      }
      rs.v_cmd = command.v_mps;
      rs.omega_cmd = command.omega_rad_s;
      world.SendCommand(rt.vehicle, command);
    }
    s.control_ms = MillisecondsSince(control_start);
    result.simulated_s = ToSeconds(t - start_ns);
    if (progress) progress(t - start_ns, end_ns - start_ns);
  }
  result.map = system.MapPoints();
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  spdlog::debug("RunFollow: {:.1f} simulated s in {:.1f} s", result.simulated_s,
                result.wall_time_s);
  return result;
}

}  // namespace mavis::pipelines
