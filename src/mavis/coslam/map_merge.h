#pragma once

// The map merge of two camera groups that meet again (CoSLAM's mergeCamGroups and the map
// merging after it, thesis notes 3.2 step 8). While two groups map apart, each triangulates its
// own points of what it sees and its poses drift on their own; when they see the same structure
// again the map holds duplicates of it in two drifted copies, and the cameras of one group do not
// re-find the other group's points (the projection is off by more than the search radius), so
// the shared-point links of the grouping never form.
//
// Detection: every detect_interval steps the current ORB descriptors of the static-mapped
// features of every two cameras in different groups are matched (mutual best, ratio test); each
// match pairs the two cameras' map points, and a similarity S_a_b (p_a = S_a_b p_b) fitted to
// the pairs by RANSAC over Umeyama keeps the pairs of the same 3D structure (inliers). Their
// count and the convex hull of their pixels become the grouping's shared-point and area evidence
// for that camera pair, so the merge thresholds of the grouper (10 points, area 0.5) decide.
//
// Merge (on the grouper's merge event): the group with more cameras (ties: the one whose id the
// merged group keeps) is the reference; the other group's cameras (poses, the poses in track and
// point histories and in the bundle-adjustment window) and the points only it observed since the
// last split move by S_ref_other (with its scale: single-camera maps drift in scale too). Then
// the inlier pairs and the pairs found by 3D proximity + descriptor after the correction are
// fused: the point with more observations stays, the other's tracks and observations move to it.
// The regular bundle adjustment then refines the merged window. CoSLAM instead re-estimates the
// key-camera poses over a graph; one similarity is the first-order version of that.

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
  // RANSAC over the matched pairs: a pair is an inlier when the corrected point lies within
  // inlier_threshold_m + inlier_threshold_ratio x its distance to the observing camera (the
  // triangulation error grows with depth).
  double inlier_threshold_m = 0.1;
  double inlier_threshold_ratio = 0.04;
  int ransac_iterations = 300;
  int min_inliers = 10;  // fewer: no evidence, no correction
  bool with_scale = true;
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
  int num_candidates = 0;  // descriptor matches between the groups' cameras
  int num_inliers = 0;     // of the similarity
  int num_moved_points = 0;
  int num_fused = 0;            // duplicates removed (inlier pairs + proximity)
  int num_fused_proximity = 0;  // of those, found by proximity after the correction
  bool applied_correction = false;
  std::string reason;                     // when no correction: why
  Sim3d S_ref_other;                      // the correction (identity unless applied)
  double correction_translation_m = 0.0;  // of the moved cameras' centres, mean
  double correction_rotation_deg = 0.0;
  double correction_scale = 1.0;
  double inlier_rms_m = 0.0;  // of the pairs after the correction
};

// Similarity S_a_b with points_a[i] ~ S_a_b * points_b[i], by RANSAC over minimal samples of 3
// pairs (Umeyama) and a refit on the inliers. thresholds_m: one inlier distance per pair (empty:
// options.inlier_threshold_m for all).
struct SimilarityRansacResult {
  bool ok = false;
  std::string reason;
  Sim3d S_a_b;
  std::vector<int> inliers;  // ascending pair indices
  double rms_m = 0.0;        // of the inliers
};
SimilarityRansacResult EstimateSimilarityRansac(std::span<const Eigen::Vector3d> points_a,
                                                std::span<const Eigen::Vector3d> points_b,
                                                std::span<const double> thresholds_m,
                                                const MapMergeOptions& options);

// Duplicates by proximity: pairs (i of a, j of b) with |a_i - b_j| < radius_m[j] and descriptor
// distance <= max_descriptor_distance (one CV_8U row per point), each point in at most one pair,
// closest pairs first.
std::vector<std::pair<int, int>> FindDuplicatesByProximity(
    std::span<const Eigen::Vector3d> points_a, const cv::Mat& descriptors_a,
    std::span<const Eigen::Vector3d> points_b, const cv::Mat& descriptors_b,
    std::span<const double> radius_m, int max_descriptor_distance);

}  // namespace mavis::coslam
