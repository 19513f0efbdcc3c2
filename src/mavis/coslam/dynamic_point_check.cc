#include "mavis/coslam/dynamic_point_check.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/so3.h"

namespace mavis::coslam {
namespace {

double MeanFocalPx(const CameraModel& camera) {
  const CameraParameters p = camera.parameters();
  if (p.intrinsics.size() >= 2) return 0.5 * (p.intrinsics[0] + p.intrinsics[1]);
  return 1.0;
}

const CameraModel& CameraAt(std::span<const CameraModel* const> cameras, int index) {
  if (index < 0 || index >= static_cast<int>(cameras.size()) || cameras[index] == nullptr) {
    throw InputError(
        "track observations", 0,
        fmt::format("camera index {} has no camera model ({} cameras)", index, cameras.size()));
  }
  return *cameras[index];
}

}  // namespace

void DynamicPointCheckOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(max_frames, 2);
  MAVIS_CHECK_OPTION_GE(min_frames, 2);
  MAVIS_CHECK_OPTION_LE(min_frames, max_frames);
  MAVIS_CHECK_OPTION_GE(outlier_count_threshold, 0);
  MAVIS_CHECK_OPTION_GT(max_epipolar_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(after_merge_factor, 1.0);
}

double EpipolarDistancePx(const CameraModel& camera_a, const TrackObservation& a,
                          const CameraModel& camera_b, const TrackObservation& b) {
  Eigen::Vector3d x_a, x_b;
  if (!camera_a.Unproject(a.uv, &x_a) || !camera_b.Unproject(b.uv, &x_b)) return -1.0;
  // T_b_a takes a's camera frame into b's: the essential matrix is [t]x R.
  const SE3d T_b_a = b.T_world_cam.inverse() * a.T_world_cam;
  const Eigen::Vector3d& t = T_b_a.translation();
  // Without baseline E vanishes and every pair is "consistent": no evidence either way.
  if (t.norm() < 1e-9) return -1.0;
  const Eigen::Matrix3d E = SO3d::Hat(t) * T_b_a.rotation().matrix();
  const Eigen::Vector3d line = E * x_a;  // in b's z = 1 plane: line . (x, y, 1) = 0
  const double norm = line.head<2>().norm();
  if (norm < 1e-12) return -1.0;  // x_a points along the baseline: the epipole, no line
  return std::abs(line.dot(x_b)) / norm * MeanFocalPx(camera_b);
}

DynamicCheckResult CheckDynamicTrack(std::span<const TrackObservation> observations,
                                     std::span<const CameraModel* const> cameras,
                                     const DynamicPointCheckOptions& options, bool after_merge) {
  options.Check();
  DynamicCheckResult result;
  if (observations.empty()) return result;
  std::int64_t current = observations.front().frame;
  for (const TrackObservation& o : observations) current = std::max(current, o.frame);
  const std::int64_t first = current - options.max_frames + 1;
  std::set<std::int64_t> frames;
  std::vector<const TrackObservation*> now, past;
  for (const TrackObservation& o : observations) {
    CameraAt(cameras, o.camera_index);  // validates every index, also outside the window
    if (!o.uv.allFinite()) {
      throw InputError("track observations", 0,
                       fmt::format("non-finite pixel in frame {}", o.frame));
    }
    if (o.frame < first) continue;
    frames.insert(o.frame);
    (o.frame == current ? now : past).push_back(&o);
  }
  result.num_frames = static_cast<int>(frames.size());
  if (result.num_frames < options.min_frames) return result;

  const double threshold =
      options.max_epipolar_error_px * (after_merge ? options.after_merge_factor : 1.0);
  for (const TrackObservation* p : past) {
    double worst = -1.0;
    for (const TrackObservation* c : now) {
      worst = std::max(worst, EpipolarDistancePx(CameraAt(cameras, p->camera_index), *p,
                                                 CameraAt(cameras, c->camera_index), *c));
    }
    if (worst < 0.0) continue;  // no usable geometry with any current view
    ++result.num_tested;
    result.max_error_px = std::max(result.max_error_px, worst);
    if (worst >= threshold) ++result.num_outliers;
  }
  result.verdict = result.num_outliers > options.outlier_count_threshold
                       ? DynamicCheckVerdict::kDynamic
                       : DynamicCheckVerdict::kStatic;
  return result;
}

}  // namespace mavis::coslam
