#pragma once

// Camera grouping by view overlap, with split and merge detection (CoSLAM's cameraGrouping and
// mergeCamGroups, thesis notes 3.2 steps 6 and 8).
//
// Cameras i and j are linked if they share more than min_shared_points current map points, the
// overlap area ratio (convex hull of the shared points over the image) is at least min_area_ratio,
// and they are closer than max_distance_ratio x the initial mean inter-camera distance. Groups are
// the connected components of the links. Between successive calls a group that fell apart is a
// split (immediate, since cameras that no longer see the same points cannot share a map); two
// groups may only join (a merge) over a link that passes the stricter merge thresholds (10 shared
// points, area ratio 0.5) and at least min_frames_between_merges frames after the last merge,
// because a merge rewrites the map and needs enough evidence. Group ids are stable: a group keeps
// the id of the previous group it holds most cameras of (ties: the smaller id).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace mavis::coslam {

struct CameraGroupingOptions {
  int min_shared_points = 0;        // link if shared > this (CoSLAM's main loop: 0)
  double min_area_ratio = 0.0;      // and area ratio >= this (CoSLAM: 0.0)
  double max_distance_ratio = 6.0;  // and distance < this x initial mean distance; <= 0: off
  int merge_min_shared_points = 10;
  double merge_min_area_ratio = 0.5;
  int min_frames_between_merges = 130;

  void Check() const;  // throws InvalidOptions naming the field
};

// The overlap evidence between the cameras in one frame. Matrices are symmetric, n x n.
struct CameraOverlap {
  Eigen::MatrixXi shared_points;             // current map points seen by both cameras
  Eigen::MatrixXd area_ratio;                // overlap area / image area, in [0, 1]
  std::vector<Eigen::Vector3d> p_world_cam;  // camera centres (same map frame)
};

struct GroupEvent {
  enum class Kind { kSplit, kMerge };
  Kind kind = Kind::kSplit;
  std::vector<int> from_group_ids;  // split: the one old group; merge: the old groups
  std::vector<int> to_group_ids;    // split: the new groups; merge: the one new group
};

struct CameraGroup {
  int id = 0;
  std::vector<int> cameras;  // ascending
};

struct CameraGroupingResult {
  std::vector<CameraGroup> groups;   // ascending by first camera
  std::vector<int> group_of_camera;  // camera -> group id
  std::vector<GroupEvent> events;
  bool merge_blocked = false;  // a merge link existed but too soon after the last merge
};

// Connected components of an undirected graph given as an adjacency matrix (true = linked).
std::vector<std::vector<int>> ConnectedComponents(const Eigen::Matrix<bool, -1, -1>& adjacency);

class CameraGrouper {
 public:
  explicit CameraGrouper(const CameraGroupingOptions& options = {});

  // One frame. The first call fixes the number of cameras and the initial mean distance (unless
  // set_initial_mean_distance was called). Bad sizes or values throw InputError.
  CameraGroupingResult Update(std::int64_t frame, const CameraOverlap& overlap);

  // Camera `camera` was placed in the map frame of `with_camera` (a lost camera re-initialised
  // from it): it belongs to that camera's group from now on, so the next Update links the two by
  // the keep thresholds; no merge event, no map merge (their map is one already). Before the
  // first Update, or for the same group, nothing changes; bad indices throw InputError.
  void Rejoin(int camera, int with_camera);

  void set_initial_mean_distance(double distance_m);
  const CameraGroupingResult& last() const { return last_; }

 private:
  CameraGroupingOptions options_;
  int num_cameras_ = 0;
  double initial_mean_distance_ = 0.0;
  bool has_previous_ = false;
  std::int64_t last_merge_frame_ = 0;
  bool has_merged_ = false;
  int next_id_ = 0;
  CameraGroupingResult last_;
};

}  // namespace mavis::coslam
