#pragma once

// The keyframe rules of the thesis (section 2.3): a new keyframe needs
//  - at least keyframe_min_frames frames since the last keyframe,
//  - a baseline to every active keyframe of at least keyframe_baseline_ratio times the running
//    mean keyframe baseline,
//  - and either (a) fewer than keyframe_old_point_ratio of the live tracks still on points
//    mapped before the last keyframe, or (b) points mapped since then on more than
//    keyframe_new_point_ratio of the mapped tracks.
// Beyond the thesis, a keyframe also comes after half the frames when fewer than
// keyframe_min_mapped_tracks mapped tracks remain (with half the baseline), so that the map
// grows before tracking fails.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/slam/slam_options.h"

namespace mavis::slam::internal {

struct KeyframeQuery {
  int frames_since_keyframe = 0;
  Eigen::Vector3d center_map = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> active_centers_map;  // the last keyframe_active keyframes
  double mean_baseline = 0.0;                       // over the last 20 keyframe pairs
  int num_tracks = 0;
  int num_mapped = 0;
  int num_old_mapped = 0;  // on points that existed when the last keyframe was made
  int num_new_mapped = 0;  // on points made since
};

struct KeyframeDecision {
  bool insert = false;
  std::string why;  // the rule that decided (for logs and tests)
};

KeyframeDecision DecideKeyframe(const KeyframeQuery& query, const SlamOptions& options);

}  // namespace mavis::slam::internal
