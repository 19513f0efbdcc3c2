#pragma once

// The SLAM map: keyframes (pose, the tracks seen in them, a thumbnail and ORB descriptors for
// relocalisation) and map points (position, covariance, the keyframes that observe them, the
// tracking counters of the thesis' outlier rule). Plain data: the SlamSystem guards it with one
// mutex shared by tracking and mapping, and the functions here assume the caller holds it.
//
// Frames: T_map_cam maps camera coordinates into the map frame (the first keyframe's camera).
// Ids start at 1 and are never reused; 0 is the invalid id.

#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/features/feature_tracker.h"
#include "mavis/geometry/se3.h"

namespace mavis::slam {

using KeyframeId = std::uint64_t;
using MapPointId = std::uint64_t;
inline constexpr KeyframeId kInvalidKeyframeId = 0;
inline constexpr MapPointId kInvalidMapPointId = 0;

// One track as a keyframe saw it.
struct KeyframeObservation {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d xn = Eigen::Vector2d::Zero();  // undistorted, z = 1 plane
  features::TrackId track_id = features::kInvalidTrackId;
  MapPointId point_id = kInvalidMapPointId;
  std::uint8_t grey = 0;  // image intensity at uv_px
};

struct Keyframe {
  KeyframeId id = kInvalidKeyframeId;
  Timestamp t_ns = 0;
  SE3d T_map_cam;
  std::vector<KeyframeObservation> observations;
  cv::Mat thumbnail;  // CV_32F, zero mean (relocaliser)
  // ORB descriptors (CV_8U, 32 bytes a row) at some observations: row i describes
  // observations[descriptor_index[i]].
  cv::Mat descriptors;
  std::vector<int> descriptor_index;

  // track id -> index into observations; rebuilt by IndexTracks (not stored in files).
  std::unordered_map<features::TrackId, int> track_index;
  void IndexTracks();
  int FindTrack(features::TrackId id) const;  // -1 if absent
};

enum class MapPointState : std::uint8_t { kGood = 0, kFalse = 1 };

struct MapPointObservation {
  KeyframeId keyframe_id = kInvalidKeyframeId;
  int index = 0;  // into the keyframe's observations
};

struct MapPoint {
  MapPointId id = kInvalidMapPointId;
  Eigen::Vector3d point_map = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  std::vector<MapPointObservation> observations;
  Timestamp first_seen_ns = 0;
  std::uint8_t grey = 0;
  int num_good_frames = 0;     // tracked frames with error < small_reprojection_error_px
  int num_outlier_frames = 0;  // tracked frames with error > max_reprojection_error_px
  MapPointState state = MapPointState::kGood;
  bool good() const { return state == MapPointState::kGood; }
};

struct Map {
  std::map<KeyframeId, Keyframe> keyframes;  // ordered by id, i.e. by time
  std::map<MapPointId, MapPoint> points;
  KeyframeId next_keyframe_id = 1;
  MapPointId next_point_id = 1;
  // Points created by mapping for tracks that may still live: track id -> point id. Tracking
  // takes them over (and clears the list) on its next frame.
  std::vector<std::pair<features::TrackId, MapPointId>> new_track_points;

  void Clear();
  int NumGoodPoints() const;
  const MapPoint* FindPoint(MapPointId id) const;
  MapPoint* FindPoint(MapPointId id);
  Keyframe* FindKeyframe(KeyframeId id);
  const Keyframe* FindKeyframe(KeyframeId id) const;

  // Marks the point false and cuts every keyframe association to it.
  void SetPointFalse(MapPointId id);
  // Removes the association of one keyframe observation (and the point's record of it); the
  // point turns false when fewer than two keyframes observe it.
  void RemoveObservation(KeyframeId keyframe_id, int index);
  // Removes a keyframe and its associations (points it leaves with < 2 views turn false).
  void RemoveKeyframe(KeyframeId id);
  // Drops false points (no keyframe refers to them).
  void PurgeFalsePoints();
};

}  // namespace mavis::slam
