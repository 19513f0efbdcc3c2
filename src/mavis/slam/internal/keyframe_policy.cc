#include "mavis/slam/internal/keyframe_policy.h"

#include <limits>

#include <fmt/format.h>

namespace mavis::slam::internal {

KeyframeDecision DecideKeyframe(const KeyframeQuery& q, const SlamOptions& options) {
  KeyframeDecision d;
  double min_baseline = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : q.active_centers_map) {
    min_baseline = std::min(min_baseline, (c - q.center_map).norm());
  }
  const double needed = options.keyframe_baseline_ratio * q.mean_baseline;
  // About to fail (the pose needs min_pose_inliers): a keyframe now, whatever the baseline, so
  // that the tracks it holds get the views they are triangulated from before they are gone.
  if (q.num_mapped < options.keyframe_critical_mapped_tracks &&
      q.frames_since_keyframe >= options.keyframe_critical_min_frames) {
    d.insert = true;
    d.why = fmt::format("only {} mapped tracks (< {}): tracking is about to fail", q.num_mapped,
                        options.keyframe_critical_mapped_tracks);
    return d;
  }
  const bool starving = q.num_mapped < options.keyframe_min_mapped_tracks;
  if (starving && q.frames_since_keyframe >= options.keyframe_min_frames / 2 &&
      min_baseline >= 0.5 * needed) {
    d.insert = true;
    d.why = fmt::format("only {} mapped tracks (< {})", q.num_mapped,
                        options.keyframe_min_mapped_tracks);
    return d;
  }
  if (q.frames_since_keyframe < options.keyframe_min_frames) {
    d.why = fmt::format("{} frames since the last keyframe (< {})", q.frames_since_keyframe,
                        options.keyframe_min_frames);
    return d;
  }
  if (min_baseline < needed) {
    d.why = fmt::format("baseline {:.3g} < {:.3g}", min_baseline, needed);
    return d;
  }
  if (q.num_old_mapped < options.keyframe_old_point_ratio * q.num_tracks) {
    d.insert = true;
    d.why = fmt::format("{} of {} tracks on old points (< {})", q.num_old_mapped, q.num_tracks,
                        options.keyframe_old_point_ratio);
    return d;
  }
  if (q.num_new_mapped > options.keyframe_new_point_ratio * q.num_mapped) {
    d.insert = true;
    d.why = fmt::format("{} of {} mapped tracks on new points (> {})", q.num_new_mapped,
                        q.num_mapped, options.keyframe_new_point_ratio);
    return d;
  }
  d.why = "enough old points tracked";
  return d;
}

}  // namespace mavis::slam::internal
