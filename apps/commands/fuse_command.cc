// mavis fuse DATASET --slam POSES.tum: runs the drone EKF (fusion/drone_ekf.h) open-loop on a
// recorded flight for analysis: the dataset's navdata0 (onboard velocity, attitude, sonar
// altitude; AR.Drone-style) and/or imu0, and the poses a monocular SLAM made of its camera
// (mavis slam's estimate.tum: T_map_cam, or T_map_body with --slam-frame body). The recording
// holds no arrival times: every SLAM pose is taken to arrive --slam-latency-s after its frame
// (navdata at once), and the EKF's delay plan (--plan) handles it as in flight.
//
// The scale: with --scale the map's metres per unit are given; otherwise the closed-form ML
// estimator (fusion/scale_estimator.h) takes pairs of SLAM and metric displacements over
// --pair-interval-s, the metric one from the filter's own navdata/IMU-only position, until it
// is ready; then the EKF gets the scale, attaches the map and refines it.
//
// Process model: the identified AR.Drone model with zero commands when the dataset has navdata
// (no commands are recorded; the 200 Hz navdata velocity carries the motion), strapdown on imu0
// otherwise. Writes --out: fused.tum (T_world_body at every SLAM pose), scale.csv, metrics.json
// (counts of every update status, the scale, and with a ground truth in the dataset the RMS
// position error after a rigid alignment of the fused trajectory to it).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/fusion/drone_ekf.h"
#include "mavis/fusion/scale_estimator.h"
#include "mavis/geometry/umeyama.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::apps {

namespace {

namespace fs = std::filesystem;

struct FuseArgs {
  std::string dataset;
  std::string slam;
  std::string slam_frame = "cam";
  std::string camera = "cam0";
  std::string out;
  std::string plan = "C";
  double slam_latency_s = 0.075;
  double scale = 0.0;  // 0: estimate
  double pair_interval_s = 1.0;
  bool overwrite = false;
};

// One input in time order.
struct Event {
  Timestamp t_ns = 0;  // arrival
  int kind = 0;        // 0 navdata, 1 imu, 2 slam
  std::size_t index = 0;
};

void RunFuse(const FuseArgs& a) {
  if (!(a.slam_latency_s >= 0.0) || !(a.pair_interval_s > 0.0) || !(a.scale >= 0.0) ||
      !std::isfinite(a.scale)) {
    throw UserError("--slam-latency-s and --scale must be >= 0, --pair-interval-s > 0");
  }
  const io::EurocDataset data = io::ReadEurocDataset(a.dataset);
  const io::EurocNavdataStream* nav = data.FindNavdata("navdata0");
  const io::EurocImuStream* imu = data.FindImu("imu0");
  if ((nav == nullptr || nav->samples.empty()) && (imu == nullptr || imu->samples.empty())) {
    throw InputError(a.dataset, 0, "the dataset has neither navdata0 nor imu0 samples");
  }
  const Trajectory slam = io::ReadTumTrajectory(a.slam);
  if (slam.empty()) throw InputError(a.slam, 0, "no poses");
  SE3d T_cam_body;
  if (a.slam_frame == "cam") {
    const io::EurocCameraStream* cam = data.FindCamera(a.camera);
    if (cam == nullptr) {
      throw InputError(
          a.dataset, 0,
          fmt::format("no camera '{}' for T_body_cam (or use --slam-frame body)", a.camera));
    }
    T_cam_body = cam->calibration.T_body_cam.inverse();
  } else if (a.slam_frame != "body") {
    throw UserError(fmt::format("--slam-frame '{}': known: cam, body", a.slam_frame));
  }

  fusion::DroneEkfOptions o = fusion::ArDrone2EkfOptions();
  o.slam_map_gravity_aligned = false;
  const bool use_nav = nav != nullptr && !nav->samples.empty();
  o.process = use_nav ? fusion::ProcessModel::kCommandModel : fusion::ProcessModel::kImu;
  if (a.plan == "A") {
    o.plan = fusion::DelayPlan::kApplyOnArrival;
  } else if (a.plan == "B") {
    o.plan = fusion::DelayPlan::kReplay;
  } else if (a.plan == "C") {
    o.plan = fusion::DelayPlan::kFrameThenDeadReckon;
  } else {
    throw UserError(fmt::format("--plan '{}': known: A, B, C", a.plan));
  }
  o.max_history_s = std::max(o.max_history_s, 2.0 * a.slam_latency_s);
  fusion::DroneEkf ekf(o);
  fusion::ScaleEstimatorOptions so;
  so.sigma_slam = 0.01;
  so.sigma_metric = 0.02;
  fusion::ScaleEstimator estimator(so);

  std::vector<Event> events;
  const Timestamp latency_ns = FromSeconds(a.slam_latency_s);
  if (use_nav) {
    for (std::size_t i = 0; i < nav->samples.size(); ++i) {
      events.push_back({nav->samples[i].t_ns, 0, i});
    }
  } else {
    for (std::size_t i = 0; i < imu->samples.size(); ++i) {
      events.push_back({imu->samples[i].t_ns, 1, i});
    }
  }
  for (std::size_t i = 0; i < slam.size(); ++i) events.push_back({slam[i].t_ns + latency_ns, 2, i});
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& x, const Event& y) { return x.t_ns < y.t_ns; });

  std::map<std::string, int> counts;
  Trajectory fused;
  std::ostringstream scale_csv;
  scale_csv << "# t [s],scale [m/unit],sigma [m/unit]\n";
  const Timestamp t0 = events.front().t_ns;
  // Pair bookkeeping before the scale: the previous pair end (SLAM position, EKF position).
  std::optional<std::pair<Timestamp, std::pair<Eigen::Vector3d, Eigen::Vector3d>>> anchor;
  double ml_scale = 0.0;
  for (const Event& e : events) {
    if (e.kind == 0) {
      const NavdataSample& n = nav->samples[e.index];
      if (!ekf.initialised()) {
        ekf.InitialiseFromNavdata(n);
        continue;
      }
      ++counts["navdata " + std::string(fusion::ToString(ekf.AddNavdata(n, e.t_ns).status))];
    } else if (e.kind == 1) {
      const ImuSample& s = imu->samples[e.index];
      if (!ekf.initialised()) {
        ekf.Initialise(s.t_ns, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                       Eigen::Vector3d::Zero());
      }
      ++counts["imu " + std::string(fusion::ToString(ekf.AddImu(s)))];
    } else {
      if (!ekf.initialised()) continue;
      const SE3d T_map_body = slam[e.index].T_world_x * T_cam_body;
      if (!ekf.scale_known()) {
        const fusion::DroneEstimate est = ekf.Estimate(e.t_ns);
        const Eigen::Vector3d p_map = T_map_body.translation();
        const SO3d R_world_map = est.R_world_body() * T_map_body.rotation().inverse();
        if (!anchor) {
          anchor = {slam[e.index].t_ns, {p_map, est.p_world()}};
        } else if (ToSeconds(slam[e.index].t_ns - anchor->first) >= a.pair_interval_s) {
          estimator.AddPair(R_world_map * (p_map - anchor->second.first),
                            est.p_world() - anchor->second.second);
          anchor = {slam[e.index].t_ns, {p_map, est.p_world()}};
        }
        if (a.scale > 0.0) {
          ekf.InitialiseScale(a.scale, 1e-3 * a.scale);
        } else if (estimator.ready()) {
          ml_scale = estimator.scale();
          ekf.InitialiseScale(ml_scale, std::max(estimator.scale_sigma(), 0.01 * ml_scale));
        }
        if (!ekf.scale_known()) continue;
      }
      const fusion::EkfUpdateResult r = ekf.AddSlamPose(
          {.t_ns = slam[e.index].t_ns, .arrival_ns = e.t_ns, .T_map_body = T_map_body});
      ++counts["slam " + std::string(fusion::ToString(r.status))];
      const fusion::DroneEstimate est = ekf.Estimate(e.t_ns);
      fused.push_back({e.t_ns, SE3d(est.R_world_body(), est.p_world())});
      if (est.map_attached) {
        scale_csv << fmt::format("{:.3f},{:.6f},{:.6f}\n", ToSeconds(e.t_ns - t0), est.scale(),
                                 est.scale_sigma());
      }
    }
  }

  nlohmann::json j;
  j["dataset"] = a.dataset;
  j["slam"] = a.slam;
  j["plan"] = fusion::ToString(o.plan);
  j["process"] = use_nav ? "command model (navdata)" : "imu";
  j["slam_latency_s"] = a.slam_latency_s;
  j["updates"] = counts;
  j["fused_poses"] = fused.size();
  j["ml_scale"] = ml_scale;
  j["scale_pairs"] = estimator.num_pairs();
  const fusion::DroneEstimate final_state = ekf.State();
  j["final_scale"] = final_state.scale_known ? final_state.scale() : 0.0;
  j["final_scale_sigma"] = final_state.scale_known ? final_state.scale_sigma() : 0.0;
  // Against the ground truth (its own world frame): rigid alignment of the fused positions.
  const io::EurocGroundTruthStream* gt =
      data.ground_truths.empty() ? nullptr : &data.ground_truths[0];
  if (gt != nullptr && !gt->samples.empty() && fused.size() >= 10) {
    std::vector<Eigen::Vector3d> src, dst;
    std::size_t k = 0;
    for (const StampedPose& p : fused) {
      while (k + 1 < gt->samples.size() && gt->samples[k + 1].t_ns <= p.t_ns) ++k;
      if (std::llabs(gt->samples[k].t_ns - p.t_ns) > 20'000'000) continue;
      src.push_back(p.T_world_x.translation());
      dst.push_back(gt->samples[k].T_world_body.translation());
    }
    const UmeyamaResult fit = AlignUmeyama(src, dst, /*with_scale=*/false);
    if (fit.ok) {
      double sum = 0.0;
      double max = 0.0;
      for (std::size_t i = 0; i < src.size(); ++i) {
        const double err = (fit.S_target_source * src[i] - dst[i]).norm();
        sum += err * err;
        max = std::max(max, err);
      }
      j["position_rms_m"] = std::sqrt(sum / static_cast<double>(src.size()));
      j["position_max_m"] = max;
      j["matched_poses"] = src.size();
    }
  }

  const fs::path out = a.out.empty() ? fs::path("runs") / "fuse" : fs::path(a.out);
  pipelines::PrepareRunFolder(out, a.overwrite || a.out.empty());
  io::WriteTumTrajectory(out / "fused.tum", fused);
  pipelines::WriteTextFile(out / "scale.csv", scale_csv.str());
  pipelines::WriteTextFile(out / "metrics.json", j.dump(2) + "\n");
  std::cout << j.dump(2) << "\n" << fmt::format("run folder {}\n", out.string());
}

}  // namespace

void RegisterFuseCommand(CLI::App& app) {
  auto args = std::make_shared<FuseArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fuse", "Run the drone EKF open-loop on a recorded dataset (navdata/IMU + SLAM poses)");
  cmd->add_option("dataset", args->dataset, "EuRoC-layout dataset (navdata0 and/or imu0)")
      ->required();
  cmd->add_option("--slam", args->slam, "SLAM poses, TUM (mavis slam's estimate.tum)")->required();
  cmd->add_option("--slam-frame", args->slam_frame, "cam (T_map_cam) or body (T_map_body)")
      ->capture_default_str();
  cmd->add_option("--camera", args->camera, "camera whose T_body_cam maps cam poses to body")
      ->capture_default_str();
  cmd->add_option("--slam-latency-s", args->slam_latency_s, "SLAM pose arrival after its frame")
      ->capture_default_str();
  cmd->add_option("--plan", args->plan, "delay handling: A, B or C")->capture_default_str();
  cmd->add_option("--scale", args->scale, "known map scale, m per unit (default: ML estimate)");
  cmd->add_option("--pair-interval-s", args->pair_interval_s, "interval of the ML scale pairs")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "run folder (default: runs/fuse, replaced)");
  cmd->add_flag("--overwrite", args->overwrite, "replace a previous run in --out");
  cmd->callback([args] { RunFuse(*args); });
}

}  // namespace mavis::apps
