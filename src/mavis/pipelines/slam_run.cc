#include "mavis/pipelines/slam_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/eval/trajectory_alignment.h"

namespace mavis::pipelines {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
using slam::TrackingState;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

StageStats Stats(std::vector<double> values) {
  StageStats s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  s.median_ms = at(0.5);
  s.p90_ms = at(0.9);
  s.max_ms = values.back();
  double sum = 0.0;
  for (const double v : values) sum += v;
  s.mean_ms = sum / static_cast<double>(values.size());
  return s;
}

bool Tracked(const slam::FrameResult& f) {
  return f.pose_valid &&
         (f.state == TrackingState::kTracking || f.state == TrackingState::kRelocalised);
}

std::vector<BlackoutRecovery> BlackoutRecoveries(const SlamRunResult& r,
                                                 const std::vector<BlackFrames>& windows) {
  std::vector<BlackoutRecovery> out;
  for (const BlackFrames& w : windows) {
    BlackoutRecovery b;
    b.window = w;
    const double end_s = w.start_s + w.duration_s;
    bool reinitialised = false;
    for (const slam::FrameResult& f : r.frames) {
      const double t_s = ToSeconds(f.t_ns - r.start_ns);
      if (t_s < w.start_s) continue;
      if (f.state == TrackingState::kLost) b.lost = true;
      if (f.state == TrackingState::kInitialising) reinitialised = true;
      if (t_s < end_s || !Tracked(f)) continue;
      // A new map started after the blackout is not a recovery: its poses are in another frame.
      if (reinitialised) break;
      b.recovered = true;
      b.recovery_s = t_s - end_s;
      b.relocalised = f.state == TrackingState::kRelocalised;
      break;
    }
    out.push_back(b);
  }
  return out;
}

void ComputeMetrics(const SlamRunOptions& options, double rate_hz, SlamRunResult& r) {
  SlamRunMetrics& m = r.metrics;
  m.num_frames = static_cast<int>(r.frames.size());
  std::map<std::string, std::vector<double>> stage_ms;
  double sum_inliers = 0.0, sum_rms = 0.0;
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    const slam::FrameResult& f = r.frames[i];
    const double t_s = ToSeconds(f.t_ns - r.start_ns);
    ++m.states[std::string(slam::ToString(f.state))];
    if (r.black[i]) ++m.num_black_frames;
    if (f.state == TrackingState::kLost) ++m.num_lost_frames;
    if (f.state == TrackingState::kRelocalised) ++m.num_relocalisations;
    if (f.pose_valid) {
      if (f.map_index + 1 > m.num_maps) {
        m.num_maps = f.map_index + 1;
        m.last_map_start_s = t_s;
      }
      ++m.num_pose_frames;
      sum_inliers += f.health.num_inliers;
      sum_rms += f.health.reprojection_rms_px;
      if (!m.initialised) {
        m.initialised = true;
        m.init_s = t_s;
      }
    } else if (!f.reason.empty()) {
      m.last_reason = f.reason;
    }
    const slam::StageTimings& s = f.timings;
    for (const auto& [name, ms] :
         {std::pair{"undistort", s.undistort_ms}, std::pair{"klt", s.klt_ms},
          std::pair{"pose", s.pose_ms}, std::pair{"keyframe", s.keyframe_ms},
          std::pair{"refind", s.refind_ms}, std::pair{"initialise", s.initialise_ms},
          std::pair{"relocalise", s.relocalise_ms}, std::pair{"total", s.total_ms}}) {
      if (ms > 0.0) stage_ms[name].push_back(ms);
    }
  }
  for (auto& [name, values] : stage_ms) m.timings[name] = Stats(std::move(values));
  if (m.num_pose_frames > 0) {
    m.mean_health_inliers = sum_inliers / m.num_pose_frames;
    m.mean_reprojection_rms_px = sum_rms / m.num_pose_frames;
  }
  m.tracked_to_end = !r.frames.empty() && r.frames.back().pose_valid;
  if (!r.frames.empty()) m.duration_s = ToSeconds(r.frames.back().t_ns - r.start_ns);
  m.num_keyframes = static_cast<int>(r.keyframes.size());
  m.num_map_points = static_cast<int>(r.map_points.size());
  m.blackouts = BlackoutRecoveries(r, options.black_frames);

  if (r.ground_truth.size() < 2) return;
  m.has_ground_truth = true;
  m.path_length_m = PathLength(r.ground_truth);
  const StampedPose& first = r.ground_truth.front();
  for (const StampedPose& p : r.ground_truth) {
    const SE3d delta = first.T_world_x.inverse() * p.T_world_x;
    if (delta.translation().norm() > options.motion_translation_m ||
        delta.rotation().angle() * 180.0 / std::numbers::pi > options.motion_rotation_deg) {
      m.motion_start_s = ToSeconds(p.t_ns - r.start_ns);
      break;
    }
  }
  if (m.initialised && m.motion_start_s >= 0.0) {
    m.init_after_motion_s = m.init_s - m.motion_start_s;
  }
  m.rpe_delta_frames = std::max(1, static_cast<int>(std::lround(options.rpe_delta_s * rate_hz)));
  m.frames = ComputeSlamErrors(r.ground_truth, r.frame_trajectory, m.rpe_delta_frames);
  // Keyframes are further apart: an RPE over one keyframe step.
  m.keyframes = ComputeSlamErrors(r.ground_truth, r.keyframe_trajectory, 1);
}

}  // namespace

BlackFrames ParseBlackFrames(const std::string& text) {
  const std::size_t colon = text.find(':');
  BlackFrames b;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used = 0;
    const std::string start = text.substr(0, colon);
    const std::string duration = text.substr(colon + 1);
    b.start_s = std::stod(start, &used);
    if (used != start.size()) throw std::invalid_argument("trailing");
    b.duration_s = std::stod(duration, &used);
    if (used != duration.size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw InvalidOptions(fmt::format(
        "invalid option: --black-frames '{}', expected T0:DURATION in seconds, e.g. 8:1", text));
  }
  if (!(b.start_s >= 0.0) || !(b.duration_s > 0.0) || !std::isfinite(b.start_s + b.duration_s)) {
    throw InvalidOptions(
        fmt::format("invalid option: --black-frames '{}': needs T0 >= 0 and DURATION > 0", text));
  }
  return b;
}

void SlamRunOptions::Check() const {
  slam.Check();
  MAVIS_CHECK_OPTION_GE(start_offset_s, 0.0);
  MAVIS_CHECK_OPTION_GT(motion_translation_m, 0.0);
  MAVIS_CHECK_OPTION_GT(motion_rotation_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(rpe_delta_s, 0.0);
  for (const BlackFrames& b : black_frames) {
    MAVIS_CHECK_OPTION_GE(b.start_s, 0.0);
    MAVIS_CHECK_OPTION_GT(b.duration_s, 0.0);
  }
}

double PathLength(const Trajectory& trajectory) {
  double length = 0.0;
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    length +=
        (trajectory[i].T_world_x.translation() - trajectory[i - 1].T_world_x.translation()).norm();
  }
  return length;
}

SlamTrajectoryErrors ComputeSlamErrors(const Trajectory& ground_truth, const Trajectory& estimate,
                                       int rpe_delta_frames,
                                       const std::optional<Sim3d>& S_world_map) {
  SlamTrajectoryErrors e;
  e.num_poses = static_cast<int>(estimate.size());
  if (estimate.size() < 3) {
    e.reason = fmt::format("{} poses, need at least 3 for a Sim(3) alignment", estimate.size());
    return e;
  }
  eval::AteOptions ate;
  ate.association.max_diff_s = 1e-3;  // the ground truth is sampled at the frame stamps
  ate.alignment.mode = S_world_map ? eval::AlignmentMode::kNone : eval::AlignmentMode::kSim3;
  const Trajectory aligned_input =
      S_world_map ? eval::TransformTrajectory(*S_world_map, estimate) : estimate;
  const eval::AteResult a = eval::ComputeAte(ground_truth, aligned_input, ate);
  if (!a.ok()) {
    e.reason = a.match.reason;
    return e;
  }
  e.ok = true;
  e.num_poses = static_cast<int>(a.translation_errors_m.size());
  e.ate_rmse_m = a.translation_m.rmse;
  e.ate_rotation_rmse_deg = a.rotation_deg.rmse;
  // The share is of the path the estimate covers: a run that tracks half the flight is not
  // credited with the other half.
  Trajectory span;
  for (const StampedPose& p : ground_truth) {
    if (p.t_ns >= estimate.front().t_ns && p.t_ns <= estimate.back().t_ns) span.push_back(p);
  }
  e.path_length_m = PathLength(span);
  e.ate_percent = e.path_length_m > 0.0 ? 100.0 * e.ate_rmse_m / e.path_length_m : 0.0;
  e.S_world_map = S_world_map ? *S_world_map : a.match.alignment.S_ref_est;
  e.scale = e.S_world_map.scale();
  eval::RpeOptions rpe;
  rpe.association = ate.association;
  rpe.alignment.mode = ate.alignment.mode;
  rpe.delta = rpe_delta_frames;
  rpe.delta_unit = eval::DeltaUnit::kFrames;
  const eval::RpeResult r = eval::ComputeRpe(ground_truth, aligned_input, rpe);
  if (r.ok()) {
    e.rpe_translation_rmse_m = r.translation_m.rmse;
    e.rpe_rotation_rmse_deg = r.rotation_deg.rmse;
  }
  return e;
}

SlamRunResult RunSlamOnDataset(const fs::path& path, const SlamRunOptions& options,
                               const SlamProgress& progress) {
  const Clock::time_point wall_start = Clock::now();
  options.Check();
  const SlamDataset dataset = OpenSlamDataset(path, options.dataset);
  SlamRunResult r;
  r.dataset = path;
  r.format = dataset.format;
  r.camera = dataset.camera_name;
  r.mapping_thread = options.slam.mapping_thread;
  r.ground_truth_source = dataset.ground_truth_source;
  r.notes = dataset.notes;

  // The stamps are checked before the first frame, so that a bad list fails at once.
  const Timestamp t_first = dataset.images.front().t_ns;
  const Timestamp t_begin = t_first + FromSeconds(options.start_offset_s);
  const Timestamp t_end = options.duration_s > 0.0 ? t_begin + FromSeconds(options.duration_s)
                                                   : std::numeric_limits<Timestamp>::max();
  std::vector<std::size_t> selected;
  for (std::size_t i = 0; i < dataset.images.size(); ++i) {
    const SlamImageRef& ref = dataset.images[i];
    if (i > 0 && ref.t_ns <= dataset.images[i - 1].t_ns) {
      throw InputError(
          ref.listed_in, ref.line,
          fmt::format("timestamp {} of {} is not after the previous image's {}", ref.t_ns,
                      ref.image.filename().string(), dataset.images[i - 1].t_ns));
    }
    if (ref.t_ns >= t_begin && ref.t_ns <= t_end) selected.push_back(i);
  }
  if (selected.empty()) {
    throw InvalidOptions(fmt::format("invalid option: start {} s / duration {} s select no image",
                                     options.start_offset_s, options.duration_s));
  }
  r.start_ns = dataset.images[selected.front()].t_ns;
  const Timestamp total_ns = dataset.images[selected.back()].t_ns - r.start_ns;
  const double rate_hz =
      selected.size() > 1 ? static_cast<double>(selected.size() - 1) / ToSeconds(total_ns) : 10.0;

  slam::SlamSystem system(dataset.camera, options.slam);
  if (!options.load_map.empty()) {
    std::ifstream in(options.load_map, std::ios::binary);
    if (!in) throw InputError(options.load_map, 0, "cannot open map file");
    try {
      system.LoadMap(in);
    } catch (const InputError& e) {
      if (e.path() == options.load_map) throw;
      throw InputError(options.load_map, 0, e.what());
    }
    spdlog::info("loaded map {} ({} keyframes)", options.load_map.string(),
                 system.Keyframes().size());
  }

  r.frames.reserve(selected.size());
  int last_map_index = 0;
  for (const std::size_t i : selected) {
    const SlamImageRef& ref = dataset.images[i];
    cv::Mat image = dataset.LoadImage(i);
    const double t_s = ToSeconds(ref.t_ns - r.start_ns);
    const bool black = std::any_of(options.black_frames.begin(), options.black_frames.end(),
                                   [t_s](const BlackFrames& b) { return b.Contains(t_s); });
    if (black) image.setTo(0);
    try {
      r.frames.push_back(system.ProcessFrame(ref.t_ns, image));
    } catch (const InputError& e) {
      throw InputError(ref.listed_in, ref.line,
                       fmt::format("image {}: {}", ref.image.string(), e.what()));
    }
    r.black.push_back(black);
    // A new map (a lost one given up): its poses are in another frame, so the trajectory
    // restarts with it.
    if (r.frames.back().pose_valid && !r.frame_trajectory.empty() &&
        r.frames.back().map_index != last_map_index) {
      r.frame_trajectory.clear();
    }
    if (r.frames.back().pose_valid) {
      last_map_index = r.frames.back().map_index;
      r.frame_trajectory.push_back({ref.t_ns, r.frames.back().T_map_cam});
    }
    if (progress) progress(ref.t_ns - r.start_ns, total_ns);
  }
  const Clock::time_point flush_start = Clock::now();
  system.Flush();
  r.metrics.flush_s = Seconds(flush_start, Clock::now());
  r.keyframes = system.Keyframes();
  r.map_points = system.MapPoints();
  std::sort(
      r.keyframes.begin(), r.keyframes.end(),
      [](const slam::KeyframeInfo& a, const slam::KeyframeInfo& b) { return a.t_ns < b.t_ns; });
  for (const slam::KeyframeInfo& k : r.keyframes) {
    if (!r.keyframe_trajectory.empty() && k.t_ns <= r.keyframe_trajectory.back().t_ns) continue;
    r.keyframe_trajectory.push_back({k.t_ns, k.T_map_cam});
  }
  if (!options.save_map.empty()) {
    std::ofstream out(options.save_map, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(options.save_map, 0, "cannot open for writing");
    system.SaveMap(out);
    out.close();
    if (!out) throw InputError(options.save_map, 0, "write failed");
  }

  std::vector<Timestamp> stamps;
  for (const slam::FrameResult& f : r.frames) stamps.push_back(f.t_ns);
  r.ground_truth = GroundTruthAtStamps(dataset.ground_truth, stamps);
  r.metrics.wall_time_s = Seconds(wall_start, Clock::now());
  r.metrics.frames_per_s =
      r.metrics.wall_time_s > 0 ? static_cast<double>(r.frames.size()) / r.metrics.wall_time_s : 0;
  ComputeMetrics(options, rate_hz, r);
  return r;
}

}  // namespace mavis::pipelines
