#include "mavis/pipelines/vo_dataset_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mavis/base/errors.h"
#include "mavis/eval/ate.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::pipelines {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double YawOf(const SO3d& R) {
  const Eigen::Matrix3d m = R.matrix();
  return std::atan2(m(1, 0), m(0, 0));
}

// The ground-truth sample nearest in time to t (the stream is sorted).
const GroundTruthSample& NearestGroundTruth(const std::vector<GroundTruthSample>& gt,
                                            Timestamp t_ns) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t_ns,
                             [](const GroundTruthSample& s, Timestamp t) { return s.t_ns < t; });
  if (it == gt.end()) return gt.back();
  if (it == gt.begin()) return *it;
  return (it->t_ns - t_ns) < (t_ns - (it - 1)->t_ns) ? *it : *(it - 1);
}

// Ground truth interpolated at t: position and velocity linearly, clamped at the ends.
std::pair<Eigen::Vector3d, Eigen::Vector3d> GroundTruthAt(const std::vector<GroundTruthSample>& gt,
                                                          Timestamp t_ns) {
  if (t_ns <= gt.front().t_ns)
    return {gt.front().T_world_body.translation(), gt.front().v_world_body};
  if (t_ns >= gt.back().t_ns) return {gt.back().T_world_body.translation(), gt.back().v_world_body};
  auto it = std::lower_bound(gt.begin(), gt.end(), t_ns,
                             [](const GroundTruthSample& s, Timestamp t) { return s.t_ns < t; });
  const GroundTruthSample& b = *it;
  const GroundTruthSample& a = *(it - 1);
  const double alpha = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return {(1 - alpha) * a.T_world_body.translation() + alpha * b.T_world_body.translation(),
          (1 - alpha) * a.v_world_body + alpha * b.v_world_body};
}

VoDatasetMetrics ComputeMetrics(const VoDatasetRunResult& r,
                                const std::vector<GroundTruthSample>& gt,
                                const std::vector<NavigationEstimate>& estimates) {
  VoDatasetMetrics m;
  if (r.estimate.empty()) return m;
  m.duration_s = ToSeconds(r.estimate.back().t_ns - r.estimate.front().t_ns);
  if (gt.empty()) return m;
  m.has_ground_truth = true;
  const Timestamp t0 = r.estimate.front().t_ns;
  const Timestamp t1 = r.estimate.back().t_ns;
  Eigen::Vector3d previous = GroundTruthAt(gt, t0).first;
  for (const GroundTruthSample& s : gt) {
    if (s.t_ns <= t0 || s.t_ns > t1) continue;
    m.distance_m += (s.T_world_body.translation() - previous).head<2>().norm();
    previous = s.T_world_body.translation();
  }
  double sum_v = 0.0, sum_tilt = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < r.estimate.size(); ++i) {
    const StampedPose& p = r.estimate[i];
    const GroundTruthSample& g = NearestGroundTruth(gt, p.t_ns);
    const Eigen::Vector3d up_est = estimates[i].R_world_body * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_true = g.T_world_body.rotation() * Eigen::Vector3d::UnitZ();
    const double tilt = std::atan2(up_est.cross(up_true).norm(), up_est.dot(up_true));
    sum_tilt += tilt * tilt;
    sum_v += (estimates[i].v_world - GroundTruthAt(gt, p.t_ns).second).head<2>().squaredNorm();
    ++n;
  }
  m.ahrs_tilt_rms_deg = std::sqrt(sum_tilt / std::max(n, 1)) * 180.0 / std::numbers::pi;
  m.velocity_rmse_mps = std::sqrt(sum_v / std::max(n, 1));
  double sum_vo = 0.0;
  int n_vo = 0;
  for (const NavigatorFrame& f : r.frames) {
    if (!f.kf_status) continue;
    const Timestamp half = f.t_ns - f.t_velocity_ns;
    if (half <= 0) continue;
    const Eigen::Vector3d v_true =
        (GroundTruthAt(gt, f.t_ns).first - GroundTruthAt(gt, f.t_ns - 2 * half).first) /
        ToSeconds(2 * half);
    sum_vo += (f.v_world_vo - v_true).head<2>().squaredNorm();
    ++n_vo;
  }
  m.vo_velocity_rmse_mps = n_vo > 0 ? std::sqrt(sum_vo / n_vo) : 0.0;
  const Eigen::Vector3d p_end_true = GroundTruthAt(gt, t1).first;
  m.final_position_error_m =
      (r.estimate.back().T_world_x.translation() - p_end_true).head<2>().norm();
  m.drift_percent = m.distance_m > 0 ? 100.0 * m.final_position_error_m / m.distance_m : 0.0;
  eval::AteOptions ate;
  ate.alignment.mode = eval::AlignmentMode::kNone;
  const eval::AteResult raw = eval::ComputeAte(r.ground_truth, r.estimate, ate);
  ate.alignment.mode = eval::AlignmentMode::kSe3;
  const eval::AteResult aligned = eval::ComputeAte(r.ground_truth, r.estimate, ate);
  m.ate_rmse_m = raw.ok() ? raw.translation_m.rmse : 0.0;
  m.ate_se3_rmse_m = aligned.ok() ? aligned.translation_m.rmse : 0.0;
  return m;
}

}  // namespace

void VoDatasetRunOptions::Check() const {
  navigator.Check();
  MAVIS_CHECK_OPTION_GE(start_offset_s, 0.0);
}

VoDatasetRunResult RunVoOnDataset(const fs::path& dataset_path, const VoDatasetRunOptions& options,
                                  const DatasetProgress& progress) {
  const Clock::time_point wall_start = Clock::now();
  options.Check();
  auto dataset = std::make_shared<const io::EurocDataset>(io::ReadEurocDataset(dataset_path));
  VoDatasetRunResult result;
  result.dataset = dataset_path;

  if (dataset->cameras.empty()) throw InputError(dataset->mav0_dir, 0, "dataset has no camera");
  const io::EurocCameraStream* camera =
      options.camera.empty() ? &dataset->cameras.front() : dataset->FindCamera(options.camera);
  if (camera == nullptr) {
    throw InputError(dataset->mav0_dir, 0,
                     fmt::format("dataset has no camera '{}'", options.camera));
  }
  if (dataset->imus.empty()) throw InputError(dataset->mav0_dir, 0, "dataset has no imu");
  if (dataset->ranges.empty()) {
    throw InputError(dataset->mav0_dir, 0, "dataset has no sonar (range) stream, e.g. sonar0");
  }
  const io::EurocRangeStream* sonar =
      options.sonar.empty() ? &dataset->ranges.front() : dataset->FindRange(options.sonar);
  if (sonar == nullptr) {
    throw InputError(dataset->mav0_dir, 0, fmt::format("dataset has no sonar '{}'", options.sonar));
  }
  result.camera = camera->name;
  result.sonar = sonar->name;

  // Play the chosen camera, the first IMU, the chosen sonar and the ground truth only.
  io::SensorPlayerOptions play;
  play.start_offset_s = options.start_offset_s;
  if (options.duration_s > 0.0) play.stop_offset_s = options.start_offset_s + options.duration_s;
  for (const std::string& name : dataset->StreamNames()) {
    const bool used =
        name == camera->name || name == dataset->imus.front().name || name == sonar->name ||
        (!dataset->ground_truths.empty() && name == dataset->ground_truths.front().name);
    if (!used) play.skip_streams.push_back(name);
  }
  io::SensorPlayer player(dataset, play);

  FlowNavigatorOptions nav_options = options.navigator;
  nav_options.vo.sonar.T_body_sonar = sonar->T_body_sensor;
  FlowNavigator navigator(camera->calibration, nav_options);

  const std::vector<GroundTruthSample> no_truth;
  const std::vector<GroundTruthSample>& gt =
      dataset->ground_truths.empty() ? no_truth : dataset->ground_truths.front().samples;
  for (const GroundTruthSample& s : gt) {
    if (s.t_ns >= player.start_ns() && s.t_ns < player.stop_ns()) {
      result.ground_truth.push_back({s.t_ns, s.T_world_body});
    }
  }

  std::vector<NavigationEstimate> estimates;  // the full estimate of each pose
  const auto emit = [&](const std::vector<NavigatorFrame>& frames) {
    for (const NavigatorFrame& f : frames) {
      result.frames.push_back(f);
      if (f.dropped) continue;
      const NavigationEstimate e = navigator.Estimate();
      if (!result.estimate.empty() && e.t_ns <= result.estimate.back().t_ns) continue;
      result.estimate.push_back({e.t_ns, SE3d(e.R_world_body, e.p_world)});
      estimates.push_back(e);
    }
  };
  const Timestamp total_ns = player.stop_ns() - player.start_ns();
  while (std::optional<Measurement> m = player.Next()) {
    if (std::holds_alternative<GroundTruthSample>(*m)) continue;
    if (!navigator.initialised()) {
      const auto* imu = std::get_if<ImuSample>(&*m);
      if (imu == nullptr) continue;  // start at the first IMU sample
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      SO3d R_yaw;
      if (!gt.empty() && options.start_at_ground_truth) {
        const GroundTruthSample& g = NearestGroundTruth(gt, imu->t_ns);
        p = g.T_world_body.translation();
        R_yaw = SO3d::RotZ(YawOf(g.T_world_body.rotation()));
      } else {
        for (const RangeSample& s : sonar->samples) {
          if (s.valid && std::isfinite(s.range_m) && s.t_ns >= imu->t_ns) {
            p.z() = s.range_m;
            break;
          }
        }
      }
      navigator.Initialise(imu->t_ns, p, R_yaw);
      result.start_ns = imu->t_ns;
    }
    navigator.Add(*m);
    emit(navigator.Process());
    if (progress) progress(TimestampOf(*m) - player.start_ns(), total_ns);
  }
  emit(navigator.Process(/*flush=*/true));
  result.counts = navigator.counts();
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  result.frames_per_s =
      result.wall_time_s > 0 ? static_cast<double>(result.frames.size()) / result.wall_time_s : 0;
  result.metrics = ComputeMetrics(result, gt, estimates);
  return result;
}

std::string VoDatasetMetricsJson(const VoDatasetRunResult& r) {
  const VoDatasetMetrics& m = r.metrics;
  nlohmann::json j = {
      {"dataset", r.dataset.string()},
      {"camera", r.camera},
      {"sonar", r.sonar},
      {"duration_s", m.duration_s},
      {"frames", r.counts.frames},
      {"vo_status", r.counts.vo_status},
      {"velocity_updates", r.counts.velocity_updates},
      {"sonar_updates", r.counts.sonar_updates},
      {"floor_rebases", r.counts.floor_rebases},
      {"wall_time_s", r.wall_time_s},
      {"frames_per_s", r.frames_per_s},
      {"has_ground_truth", m.has_ground_truth},
  };
  if (m.has_ground_truth) {
    j["distance_m"] = m.distance_m;
    j["velocity_rmse_mps"] = m.velocity_rmse_mps;
    j["vo_velocity_rmse_mps"] = m.vo_velocity_rmse_mps;
    j["final_position_error_m"] = m.final_position_error_m;
    j["drift_percent"] = m.drift_percent;
    j["ate"] = {{"rmse_m", m.ate_rmse_m}, {"se3_rmse_m", m.ate_se3_rmse_m}};
    j["ahrs_tilt_rms_deg"] = m.ahrs_tilt_rms_deg;
  }
  return j.dump(2) + "\n";
}

void WriteVoDatasetRun(const fs::path& out, const VoDatasetRunResult& result) {
  io::TumWriteOptions tum;
  tum.comment = fmt::format("{}: estimated T_world_body (VO + KF + AHRS)", result.dataset.string());
  io::WriteTumTrajectory(out / "estimate.tum", result.estimate, tum);
  if (!result.ground_truth.empty()) {
    tum.comment = "ground truth T_world_body of the dataset";
    io::WriteTumTrajectory(out / "groundtruth.tum", result.ground_truth, tum);
  }
  WriteTextFile(out / "frames.csv", FormatFramesCsv(result.frames, result.start_ns));
  std::string timing = "# t [s],vo [ms],kf [ms]\n";
  for (const NavigatorFrame& f : result.frames) {
    timing += fmt::format("{},{},{}\n", ToSeconds(f.t_ns - result.start_ns), f.vo_ms, f.kf_ms);
  }
  WriteTextFile(out / "timing.csv", timing);
  WriteTextFile(out / "metrics.json", VoDatasetMetricsJson(result));
}

}  // namespace mavis::pipelines
