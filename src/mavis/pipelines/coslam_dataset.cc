#include "mavis/pipelines/coslam_dataset.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <set>
#include <system_error>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/coslam/co_slam_system.h"
#include "mavis/io/euroc_dataset.h"

namespace mavis::pipelines {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// Index of the stamp in `stamps` (increasing) nearest to t; ties go to the earlier one.
std::size_t Nearest(const std::vector<Timestamp>& stamps, Timestamp t) {
  auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (it == stamps.end()) return stamps.size() - 1;
  const std::size_t i = static_cast<std::size_t>(it - stamps.begin());
  if (i == 0) return 0;
  return (t - stamps[i - 1]) <= (stamps[i] - t) ? i - 1 : i;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

StageStats Stats(const std::vector<double>& v) {
  StageStats s;
  if (v.empty()) return s;
  s.median_ms = Percentile(v, 0.5);
  s.p90_ms = Percentile(v, 0.9);
  s.max_ms = *std::max_element(v.begin(), v.end());
  double sum = 0.0;
  for (const double x : v) sum += x;
  s.mean_ms = sum / static_cast<double>(v.size());
  return s;
}

double RotationAngleDeg(const SO3d& R) {
  const Eigen::AngleAxisd aa(R.matrix());
  return std::abs(aa.angle()) * 180.0 / std::numbers::pi;
}

// Which cameras to run: the given ones, or cam0 of every vehicle folder.
std::vector<CoSlamCameraRef> ResolveCameras(const fs::path& dataset,
                                            const CoSlamDatasetOptions& options) {
  std::vector<CoSlamCameraRef> refs = options.cameras;
  if (refs.empty()) {
    for (const fs::path& mav : io::ListEurocMavFolders(dataset)) {
      refs.push_back({mav.filename().string(), "cam0"});
    }
    if (refs.size() < 2) {
      throw InputError(dataset, 0,
                       fmt::format("{} vehicle folder(s) (mav0, mav1, ...): the default cameras "
                                   "(cam0 of every vehicle) need two; name the cameras, e.g. "
                                   "--cameras mav0/cam0,mav0/cam1",
                                   refs.size()));
    }
  }
  if (refs.size() < 2 || refs.size() > 4) {
    throw InvalidOptions(
        fmt::format("invalid option: cameras: {} given, CoSLAM takes 2 to 4", refs.size()));
  }
  std::set<std::string> seen;
  for (const CoSlamCameraRef& r : refs) {
    if (!seen.insert(r.Label()).second) {
      throw InvalidOptions(fmt::format("invalid option: cameras: {} given twice", r.Label()));
    }
  }
  return refs;
}

}  // namespace

std::vector<CoSlamCameraRef> ParseCoSlamCameras(const std::string& text) {
  std::vector<CoSlamCameraRef> refs;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t comma = text.find(',', begin);
    const std::string item =
        Trim(text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    const auto bad = [&](const std::string& why) {
      return InvalidOptions(fmt::format(
          "invalid option: --cameras '{}': item '{}' {}; expected MAV/CAMERA items such as "
          "mav0/cam0,mav1/cam0",
          text, item, why));
    };
    if (item.empty()) throw bad("is empty");
    CoSlamCameraRef ref;
    const std::size_t slash = item.find('/');
    if (slash == std::string::npos) {
      ref.camera = item;
    } else {
      ref.mav_folder = item.substr(0, slash);
      ref.camera = item.substr(slash + 1);
      if (ref.mav_folder.empty() || ref.camera.empty() ||
          ref.camera.find('/') != std::string::npos) {
        throw bad("is not MAV/CAMERA");
      }
    }
    refs.push_back(ref);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return refs;
}

CoSlamStartPoses ParseCoSlamStartPoses(const std::string& text) {
  if (text == "groundtruth") return CoSlamStartPoses::kGroundTruth;
  if (text == "none") return CoSlamStartPoses::kNone;
  throw InvalidOptions(
      fmt::format("invalid option: --start-poses '{}': expected groundtruth or none", text));
}

const char* ToString(CoSlamStartPoses start_poses) {
  return start_poses == CoSlamStartPoses::kNone ? "none" : "groundtruth";
}

FrameSync SynchroniseFrames(const std::vector<std::vector<Timestamp>>& stamps,
                            Timestamp tolerance_ns) {
  if (stamps.size() < 2) {
    throw InvalidOptions(
        fmt::format("synchronisation needs at least two cameras, {} given", stamps.size()));
  }
  if (tolerance_ns < 0) {
    throw InvalidOptions(fmt::format("invalid option: sync tolerance {} ns < 0", tolerance_ns));
  }
  const std::size_t n = stamps.size();
  const std::vector<Timestamp>& ref = stamps.front();
  // match[c][k]: the frame of camera c for reference frame k, -1 when none.
  std::vector<std::vector<int>> match(n, std::vector<int>(ref.size(), -1));
  for (std::size_t k = 0; k < ref.size(); ++k) match[0][k] = static_cast<int>(k);
  for (std::size_t c = 1; c < n && !ref.empty(); ++c) {
    for (std::size_t j = 0; j < stamps[c].size(); ++j) {
      const Timestamp s = stamps[c][j];
      const std::size_t k = Nearest(ref, s);
      if (std::abs(ref[k] - s) > tolerance_ns) continue;
      // Mutual nearest: of two frames of c near one reference frame the nearer one joins.
      if (Nearest(stamps[c], ref[k]) != j) continue;
      match[c][k] = static_cast<int>(j);
    }
  }
  FrameSync sync;
  sync.max_offset_ns.assign(n, 0);
  std::vector<int> used(n, 0);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    bool all = true;
    for (std::size_t c = 0; c < n; ++c) all = all && match[c][k] >= 0;
    if (!all) continue;
    sync.t_ns.push_back(ref[k]);
    std::vector<int> row(n);
    for (std::size_t c = 0; c < n; ++c) {
      row[c] = match[c][k];
      ++used[c];
      sync.max_offset_ns[c] = std::max(sync.max_offset_ns[c], std::abs(stamps[c][row[c]] - ref[k]));
    }
    sync.index.push_back(std::move(row));
  }
  sync.dropped.resize(n);
  for (std::size_t c = 0; c < n; ++c) {
    sync.dropped[c] = static_cast<int>(stamps[c].size()) - used[c];
  }
  return sync;
}

coslam::CoSlamOptions CoSlamDatasetOptions::DefaultCoSlamOptions() {
  coslam::CoSlamOptions o;
  // A recorded target can be small in the image: a few certain dynamic points give a position.
  o.target.min_points = 3;
  return o;
}

void CoSlamDatasetOptions::Check() const {
  coslam.Check();
  MAVIS_CHECK_OPTION_GE(sync_tolerance_s, 0.0);
  MAVIS_CHECK_OPTION_GE(start_offset_s, 0.0);
  MAVIS_CHECK_OPTION_GE(rpe_delta_frames, 1);
  if (!cameras.empty() && (cameras.size() < 2 || cameras.size() > 4)) {
    throw InvalidOptions(
        fmt::format("invalid option: cameras: {} given, CoSLAM takes 2 to 4", cameras.size()));
  }
}

namespace {

// Solves the markers' world frame and moves the estimates, the map and the dynamic points into
// it (the covariances rotate and scale with it).
void ApplyMarkerFrame(const coslam::MarkerWorldFrame& frame, CoSlamDatasetResult* r) {
  MarkerFrameMetrics& m = r->metrics.markers;
  m.result = frame.Solve();
  if (!m.result.ok) {
    r->events.push_back("markers: no world frame: " + m.result.reason);
    return;
  }
  const Sim3d& S = m.result.S_world_map;
  for (CoSlamDatasetCamera& c : r->cameras) {
    for (StampedPose& sample : c.estimate) sample.T_world_x = S.TransformPose(sample.T_world_x);
  }
  const Eigen::Matrix3d sR = S.scale() * S.rotation().matrix();
  for (coslam::MapPointSummary& p : r->map) {
    p.p_world = S * p.p_world;
    p.covariance = sR * p.covariance * sR.transpose();
  }
  for (Eigen::Vector3d& p : r->dynamic_points) p = S * p;
  // The per-step results too; a pose covariance's translation part ([rho; phi], right
  // perturbation) scales with the map.
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Identity();
  J.topLeftCorner<3, 3>() *= S.scale();
  for (CoSlamDatasetStep& step : r->steps) {
    for (coslam::CameraResult& c : step.cameras) {
      if (!c.pose_valid) continue;
      c.T_world_cam = S.TransformPose(c.T_world_cam);
      c.covariance = J * c.covariance * J.transpose();
    }
    if (step.target.valid) {
      coslam::TargetEstimate& t = step.target;
      for (Eigen::Vector3d* p :
           {&t.p_world, &t.p_smoothed_world, &t.p_medoid_world, &t.p_measured_world}) {
        *p = S * *p;
      }
      t.v_world = S.scale() * (S.rotation() * t.v_world);
      t.sigma_p_m *= S.scale();
    }
  }
  m.applied = true;
  r->events.push_back(fmt::format(
      "markers: world frame from {} markers ({} corners), scale {:.4f}, corner RMS {:.4f} m; "
      "poses and map moved into it",
      m.result.num_markers, m.result.num_corners, S.scale(), m.result.rms_m));
}

// Start poses per camera. Cameras of a vehicle with ground truth start at it (its first sample
// when it begins after the first step: a rig's cameras then still start at their calibrated
// relative pose); a vehicle without ground truth puts its body at the identity when it is the
// only vehicle (a rig's baseline is then all that is known), else its cameras start unknown.
void SetStartPoses(CoSlamStartPoses mode, Timestamp t0_ns, std::vector<CoSlamDatasetCamera>* cams) {
  std::set<std::string> vehicles;
  for (const CoSlamDatasetCamera& c : *cams) vehicles.insert(c.ref.mav_folder);
  for (CoSlamDatasetCamera& c : *cams) {
    if (mode == CoSlamStartPoses::kNone) {
      c.start_pose_source = "none";
      continue;
    }
    const Trajectory& gt = c.dataset.ground_truth;
    if (!gt.empty()) {
      const Trajectory at = GroundTruthAtStamps(gt, {t0_ns});
      if (!at.empty()) {
        c.T_world_cam_start = at.front().T_world_x;
        c.start_pose_source = "groundtruth";
      } else {
        c.T_world_cam_start = gt.front().T_world_x;
        c.start_pose_source =
            fmt::format("groundtruth (its first sample, {:.3f} s after the first step)",
                        ToSeconds(gt.front().t_ns - t0_ns));
      }
    } else if (vehicles.size() == 1) {
      c.T_world_cam_start = c.dataset.T_body_cam;
      c.start_pose_source = "calibration (body at identity)";
    } else {
      c.start_pose_source = "none (no ground truth)";
    }
  }
}

void ComputeMetrics(const CoSlamDatasetOptions& options, CoSlamDatasetResult* r) {
  CoSlamDatasetMetrics& m = r->metrics;
  const std::size_t n = r->cameras.size();
  m.num_cameras = static_cast<int>(n);
  m.num_steps = static_cast<int>(r->steps.size());
  m.dropped_frames = r->sync.dropped;
  for (const Timestamp t : r->sync.max_offset_ns) {
    m.sync_max_offset_s = std::max(m.sync_max_offset_s, ToSeconds(t));
  }
  for (const CoSlamDatasetStep& s : r->steps) {
    if (!m.initialised && s.initialised) {
      m.initialised = true;
      m.init_s = ToSeconds(s.t_ns - r->start_ns);
    }
    if (!s.initialised) m.init_reason = s.reason;
    m.num_dynamic_observations += s.num_dynamic;
  }
  bool all_known = true;
  for (const CoSlamDatasetCamera& c : r->cameras) all_known = all_known && c.T_world_cam_start;
  m.metric_map =
      (m.initialised && all_known && !r->steps.empty() && r->steps.front().initialised) ||
      m.markers.applied;

  std::vector<Timestamp> stamps;
  for (const CoSlamDatasetStep& s : r->steps) stamps.push_back(s.t_ns);
  for (std::size_t c = 0; c < n; ++c) {
    CoSlamDatasetCamera& cam = r->cameras[c];
    CoSlamCameraMetrics cm;
    cm.label = cam.ref.Label();
    cm.num_steps = m.num_steps;
    double inliers = 0.0, rms = 0.0;
    for (const CoSlamDatasetStep& s : r->steps) {
      const coslam::CameraResult& cr = s.cameras[c];
      ++cm.states[std::string(coslam::ToString(cr.state))];
      if (cr.pose_valid) {
        if (cm.num_pose_steps == 0) cm.first_pose_s = ToSeconds(s.t_ns - r->start_ns);
        ++cm.num_pose_steps;
        inliers += cr.health.num_static_inliers;
        rms += cr.health.reprojection_rms_px;
      } else {
        cm.last_reason = cr.reason.empty() ? s.reason : cr.reason;
      }
    }
    if (cm.num_pose_steps > 0) {
      cm.mean_static_inliers = inliers / cm.num_pose_steps;
      cm.mean_reprojection_rms_px = rms / cm.num_pose_steps;
    }
    if (!cam.dataset.ground_truth.empty()) {
      cam.ground_truth = GroundTruthAtStamps(cam.dataset.ground_truth, stamps);
    }
    if (!cam.ground_truth.empty()) {
      m.has_ground_truth = true;
      cm.path_length_m = PathLength(cam.ground_truth);
      cm.sim3 = ComputeSlamErrors(cam.ground_truth, cam.estimate, options.rpe_delta_frames);
      if (m.metric_map) {
        cm.metric =
            ComputeSlamErrors(cam.ground_truth, cam.estimate, options.rpe_delta_frames, Sim3d());
      } else {
        cm.metric.reason = m.initialised
                               ? "the map is up to scale (not initialised at the first step from "
                                 "known start poses)"
                               : "the map never initialised";
      }
    }
    m.cameras.push_back(std::move(cm));
  }

  // Rig pairs: cameras of one vehicle.
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      if (r->cameras[a].ref.mav_folder != r->cameras[b].ref.mav_folder) continue;
      RigPairMetrics p;
      p.camera_a = static_cast<int>(a);
      p.camera_b = static_cast<int>(b);
      const SE3d T_a_b_cal =
          r->cameras[a].dataset.T_body_cam.inverse() * r->cameras[b].dataset.T_body_cam;
      p.calibrated_m = T_a_b_cal.translation().norm();
      std::vector<double> raw, ratio;
      double rot_sq = 0.0;
      for (const CoSlamDatasetStep& s : r->steps) {
        if (!s.cameras[a].pose_valid || !s.cameras[b].pose_valid) continue;
        const SE3d T_a_b = s.cameras[a].T_world_cam.inverse() * s.cameras[b].T_world_cam;
        const double d = T_a_b.translation().norm();
        raw.push_back(d);
        if (d > 1e-9) ratio.push_back(p.calibrated_m / d);
        const double rot = RotationAngleDeg(T_a_b.rotation().inverse() * T_a_b_cal.rotation());
        rot_sq += rot * rot;
      }
      p.num_steps = static_cast<int>(raw.size());
      if (!m.metric_map && !ratio.empty()) p.scale = Percentile(ratio, 0.5);
      double sum = 0.0, sq = 0.0;
      for (const double d : raw) {
        const double scaled = p.scale * d;
        p.distance_m.push_back(scaled);
        sum += scaled;
        const double e = scaled - p.calibrated_m;
        sq += e * e;
        p.max_abs_error_m = std::max(p.max_abs_error_m, std::abs(e));
      }
      if (!raw.empty()) {
        p.mean_m = sum / raw.size();
        p.rms_error_m = std::sqrt(sq / raw.size());
        p.relative_rotation_rms_deg = std::sqrt(rot_sq / raw.size());
      }
      m.rig_pairs.push_back(std::move(p));
    }
  }

  // Depths of the final static points at each camera's last pose.
  for (std::size_t c = 0; c < n; ++c) {
    const coslam::CameraResult* last = nullptr;
    for (auto it = r->steps.rbegin(); it != r->steps.rend() && last == nullptr; ++it) {
      if (it->cameras[c].pose_valid) last = &it->cameras[c];
    }
    if (last == nullptr) continue;
    DepthStats d;
    d.camera = static_cast<int>(c);
    const SE3d T_cam_world = last->T_world_cam.inverse();
    double scale = 1.0;
    for (const RigPairMetrics& p : m.rig_pairs) {
      if (p.camera_a == d.camera || p.camera_b == d.camera) scale = p.scale;
    }
    std::vector<double> z;
    for (const coslam::MapPointSummary& p : r->map) {
      if (p.state != coslam::MapPointState::kStatic) continue;
      const double depth = (T_cam_world * p.p_world).z() * scale;
      if (depth <= 0.0) {
        ++d.num_behind;
        continue;
      }
      z.push_back(depth);
    }
    d.num_points = static_cast<int>(z.size());
    d.p10_m = Percentile(z, 0.1);
    d.median_m = Percentile(z, 0.5);
    d.p90_m = Percentile(z, 0.9);
    m.depths.push_back(d);
  }

  for (const coslam::MapPointSummary& p : r->map) {
    if (p.state == coslam::MapPointState::kStatic) ++m.final_static;
    if (p.state == coslam::MapPointState::kDynamic) ++m.final_dynamic;
    if (p.state == coslam::MapPointState::kUncertain) ++m.final_uncertain;
  }

  std::map<std::string, std::vector<double>> stage;
  for (const CoSlamDatasetStep& s : r->steps) {
    const coslam::CoSlamTimings& t = s.timings;
    stage["front_end"].push_back(t.front_end_ms);
    stage["pose"].push_back(t.pose_ms);
    stage["classify"].push_back(t.classify_ms);
    stage["grouping"].push_back(t.grouping_ms);
    stage["mapping"].push_back(t.mapping_ms);
    stage["ba"].push_back(t.ba_ms);
    stage["target"].push_back(t.target_ms);
    stage["total"].push_back(t.total_ms);
    if (t.initialise_ms > 0.0) stage["initialise"].push_back(t.initialise_ms);
  }
  for (const auto& [name, v] : stage) m.timings[name] = Stats(v);
}

}  // namespace

CoSlamDatasetResult RunCoSlamOnDataset(const fs::path& dataset, const CoSlamDatasetOptions& options,
                                       const CoSlamProgress& progress) {
  options.Check();
  std::error_code ec;
  if (!fs::exists(dataset, ec)) throw InputError(dataset, 0, "no such dataset folder");
  if (!fs::is_directory(dataset, ec)) {
    throw InputError(dataset, 0, "is a file; expected a dataset folder");
  }
  CoSlamDatasetResult r;
  r.dataset = dataset;
  for (const CoSlamCameraRef& ref : ResolveCameras(dataset, options)) {
    CoSlamDatasetCamera cam;
    cam.ref = ref;
    cam.dataset = OpenSlamDataset(dataset, {.camera = ref.camera, .mav_folder = ref.mav_folder});
    if (cam.dataset.format != SlamDatasetFormat::kEuroc) {
      throw InputError(dataset, 0, "collaborative SLAM reads EuRoC/ASL datasets (mav0, mav1, ...)");
    }
    for (const std::string& note : cam.dataset.notes) {
      r.notes.push_back(fmt::format("{}: {}", ref.Label(), note));
    }
    r.cameras.push_back(std::move(cam));
  }
  const std::size_t n = r.cameras.size();

  std::vector<std::vector<Timestamp>> stamps(n);
  for (std::size_t c = 0; c < n; ++c) {
    for (const SlamImageRef& im : r.cameras[c].dataset.images) stamps[c].push_back(im.t_ns);
  }
  const FrameSync all = SynchroniseFrames(stamps, FromSeconds(options.sync_tolerance_s));
  if (all.t_ns.empty()) {
    throw InputError(r.cameras[1].dataset.images.front().listed_in, 0,
                     fmt::format("no frame of {} lies within {:.1f} ms of a frame of {}: the "
                                 "cameras cannot be synchronised",
                                 r.cameras[1].ref.Label(), options.sync_tolerance_s * 1e3,
                                 r.cameras[0].ref.Label()));
  }
  // The time window (seconds after the first synchronised step).
  r.sync = all;
  r.sync.t_ns.clear();
  r.sync.index.clear();
  const Timestamp first_ns = all.t_ns.front();
  for (std::size_t k = 0; k < all.t_ns.size(); ++k) {
    const double t_s = ToSeconds(all.t_ns[k] - first_ns);
    if (t_s < options.start_offset_s - 1e-9) continue;
    if (options.duration_s > 0.0 && t_s > options.start_offset_s + options.duration_s + 1e-9) {
      break;
    }
    r.sync.t_ns.push_back(all.t_ns[k]);
    r.sync.index.push_back(all.index[k]);
  }
  if (r.sync.t_ns.empty()) {
    throw InvalidOptions(fmt::format("invalid option: start {} s is after the last step ({:.2f} s)",
                                     options.start_offset_s,
                                     ToSeconds(all.t_ns.back() - first_ns)));
  }
  r.start_ns = r.sync.t_ns.front();
  for (std::size_t c = 0; c < n; ++c) {
    if (all.dropped[c] > 0) {
      r.events.push_back(fmt::format(
          "sync: {} of {} frames of {} dropped (no frame of every other camera within {:.1f} ms)",
          all.dropped[c], stamps[c].size(), r.cameras[c].ref.Label(),
          options.sync_tolerance_s * 1e3));
    }
  }

  SetStartPoses(options.start_poses, r.start_ns, &r.cameras);
  std::vector<std::shared_ptr<const CameraModel>> models;
  std::vector<std::optional<SE3d>> start;
  for (const CoSlamDatasetCamera& c : r.cameras) {
    models.push_back(c.dataset.camera);
    start.push_back(c.T_world_cam_start);
    r.events.push_back(fmt::format("camera {}: {} {}x{}, start pose: {}", c.ref.Label(),
                                   c.dataset.camera->model_name(), c.dataset.camera->width(),
                                   c.dataset.camera->height(), c.start_pose_source));
  }
  coslam::CoSlamSystem system(models, options.coslam, options.front_end);
  system.SetKnownStartPoses(start);
  std::optional<features::AprilTagDetector> marker_detector;
  std::optional<coslam::MarkerWorldFrame> marker_frame;
  if (!options.markers.empty()) {
    marker_detector.emplace(options.april_tag);
    marker_frame.emplace(options.markers, options.marker_frame);
    r.metrics.markers.used = true;
  }

  const Clock::time_point wall_start = Clock::now();
  const Timestamp total_ns = r.sync.t_ns.back() - r.start_ns;
  std::vector<std::string> last_state(n);
  std::string last_reason;
  bool was_initialised = false;
  for (std::size_t k = 0; k < r.sync.t_ns.size(); ++k) {
    const Timestamp t_ns = r.sync.t_ns[k];
    std::vector<cv::Mat> images(n);
    for (std::size_t c = 0; c < n; ++c) {
      images[c] = r.cameras[c].dataset.LoadImage(static_cast<std::size_t>(r.sync.index[k][c]));
    }
    const coslam::CoSlamStep step = system.ProcessImages(t_ns, images);
    const double t_s = ToSeconds(t_ns - r.start_ns);

    CoSlamDatasetStep s;
    s.t_ns = t_ns;
    s.initialised = step.initialised;
    s.reason = step.reason;
    s.cameras = step.cameras;
    s.num_groups = static_cast<int>(step.groups.size());
    s.num_dynamic = static_cast<int>(step.dynamic_points.size());
    s.target = step.target;
    s.map = step.map;
    s.ba_ran = step.ba_ran;
    s.ba_final_rms_px = step.ba_final_rms_px;
    s.timings = step.timings;

    if (step.initialised && !was_initialised) {
      r.events.push_back(
          fmt::format("{:.3f} s: map initialised ({} static points)", t_s, step.map.num_static));
    } else if (!step.initialised && step.reason != last_reason) {
      r.events.push_back(fmt::format("{:.3f} s: not initialised: {}", t_s, step.reason));
      last_reason = step.reason;
    }
    was_initialised = step.initialised;
    for (std::size_t c = 0; c < n; ++c) {
      const coslam::CameraResult& cr = step.cameras[c];
      const std::string state(coslam::ToString(cr.state));
      if (state != last_state[c]) {
        std::string why = cr.reason;
        if (cr.health.placed_from >= 0 && cr.health.placed_from < static_cast<int>(n)) {
          why = "placed from " + r.cameras[cr.health.placed_from].ref.Label() + "'s view";
        }
        r.events.push_back(fmt::format("{:.3f} s: {} {}{}", t_s, r.cameras[c].ref.Label(), state,
                                       why.empty() ? "" : " (" + why + ")"));
        last_state[c] = state;
      }
      if (cr.pose_valid) r.cameras[c].estimate.push_back({t_ns, cr.T_world_cam});
      if (cr.pose_valid && marker_frame) {
        const std::vector<features::AprilTagDetection> found = marker_detector->Detect(images[c]);
        for (const features::AprilTagDetection& d : found) ++r.metrics.markers.detections[d.id];
        marker_frame->Add(*models[c], cr.T_world_cam, found);
      }
    }
    for (const coslam::GroupEvent& e : step.group_events) {
      r.events.push_back(fmt::format("{:.3f} s: groups {} {} -> {}", t_s,
                                     e.kind == coslam::GroupEvent::Kind::kMerge ? "merge" : "split",
                                     fmt::join(e.from_group_ids, "+"),
                                     fmt::join(e.to_group_ids, "+")));
    }
    for (const coslam::DynamicPoint& d : step.dynamic_points) r.dynamic_points.push_back(d.p_world);
    r.steps.push_back(std::move(s));
    if (progress) progress(t_ns - r.start_ns, total_ns);
  }
  r.map = system.MapPoints();
  if (marker_frame) ApplyMarkerFrame(*marker_frame, &r);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  ComputeMetrics(options, &r);
  r.metrics.wall_time_s = wall_s;
  r.metrics.steps_per_s = wall_s > 0.0 ? r.steps.size() / wall_s : 0.0;
  return r;
}

}  // namespace mavis::pipelines
