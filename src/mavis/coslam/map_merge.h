#pragma once

// The map merge of two camera groups that meet again (CoSLAM's mergeCamGroups and the map
// merging after it, thesis notes 3.2 step 8). While two groups map apart, each triangulates its
// own points of what it sees and its poses drift on their own; when they see the same structure
// again the map holds duplicates of it in two drifted copies, and the cameras of one group do not
// re-find the other group's points (the projection is off by more than the search radius), so
// the shared-point links of the grouping never form.
//
// Detection: every detect_interval steps, for every two cameras a and b in different groups,
// the ORB descriptors of a's static-mapped features (3D points in a's group frame) are matched
// with those of all of b's current features (mutual best, ratio test), and PnP-RANSAC places
// camera b in a's group frame from those 2D-3D matches (and the same the other way round; the
// one with more inliers counts). Matching against all of b's features, not only its mapped ones,
// matters: two cameras that mapped the same wall apart rarely chose the same corners (on the
// arena's brick walls 19 % of the corners of one view have a partner within 2 px in the other
// view 20 deg away), so two sets of mapped features share few points, while one map against a
// whole frame is a relocalisation, which works. The PnP inliers and the convex hull of their
// pixels become the grouping's shared-point and area evidence for that camera pair, so the merge
// thresholds of the grouper (10 points, area 0.5) decide.
//
// The correction S_a_b (p_a = S_a_b p_b) puts camera b where PnP found it in a's frame; its
// scale (single-camera maps drift in scale too) is the median ratio of the depths in camera b of
// the inliers' points in a's map and of the points b's group mapped for the same features.
//
// Merge (on the grouper's merge event): the group with more cameras (ties: the one whose id the
// merged group keeps) is the reference; the other group's cameras (poses, the poses in track and
// point histories and in the bundle-adjustment window) and the points only it observed since the
// last split move by S_ref_other, the correction of the best-supported camera pair. Then the
// inlier features that both groups had mapped and the pairs found by 3D proximity + descriptor
// after the correction are fused: the point with more observations stays, the other's tracks and
// observations move to it. The regular bundle adjustment then refines the merged window. CoSLAM
// instead re-estimates the key-camera poses over a graph; one similarity is the first-order version
// of that.

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/geometry/sim3.h"

namespace mavis::coslam {

struct MapMergeOptions {
  bool detect_across_groups = true;  // the descriptor evidence for the grouping
  bool merge_maps = true;            // correction + fusion on a merge event; false: groups only
  int detect_interval = 5;           // steps between cross-group matchings
  int max_descriptor_distance = 50;  // Hamming bits (of 256)
  double descriptor_ratio = 0.8;
  // PnP-RANSAC of one camera against the other group's map.
  double pnp_error_px = 4.0;
  int pnp_iterations = 500;
  int min_inliers = 10;  // fewer: no evidence, no correction
  bool with_scale = true;
  int min_scale_pairs = 3;        // fewer inliers mapped by both groups: scale 1
  double max_scale_change = 0.3;  // |log s| above log(1 + this): rejected as implausible
  // Fusion after the correction: a point of the moved group and one of the reference group
  // closer than this (and ratio x depth), with descriptors within max_descriptor_distance.
  double fuse_radius_m = 0.1;
  double fuse_radius_ratio = 0.02;
  std::uint64_t seed = 1;

  void Check() const;  // throws InvalidOptions naming the field
};

// What one merge did (CoSlamStep::map_merges).
struct MapMergeReport {
  std::int64_t frame = 0;
  std::vector<int> reference_cameras;
  std::vector<int> moved_cameras;
  int camera_in_reference = -1;  // the camera pair whose PnP gave the correction
  int camera_in_other = -1;
  int num_candidates = 0;   // descriptor matches of that pair (2D-3D)
  int num_inliers = 0;      // of its PnP
  int num_scale_pairs = 0;  // inliers mapped by both groups (the scale, the fused pairs)
  int num_moved_points = 0;
  int num_fused = 0;            // duplicates removed (inlier pairs + proximity)
  int num_fused_proximity = 0;  // of those, found by proximity after the correction
  bool applied_correction = false;
  std::string reason;                     // when no correction: why
  Sim3d S_ref_other;                      // the correction (identity unless applied)
  double correction_translation_m = 0.0;  // of the moved cameras' centres, mean
  double correction_rotation_deg = 0.0;
  double correction_scale = 1.0;
  double pnp_rms_px = 0.0;  // of the PnP inliers
};

// Duplicates by proximity: pairs (i of a, j of b) with |a_i - b_j| < radius_m[j] and descriptor
// distance <= max_descriptor_distance (one CV_8U row per point), each point in at most one pair,
// closest pairs first.
std::vector<std::pair<int, int>> FindDuplicatesByProximity(
    std::span<const Eigen::Vector3d> points_a, const cv::Mat& descriptors_a,
    std::span<const Eigen::Vector3d> points_b, const cv::Mat& descriptors_b,
    std::span<const double> radius_m, int max_descriptor_distance);

}  // namespace mavis::coslam
