#pragma once

// LocalMapper: what happens after a keyframe is inserted (thesis MapMaker): new points are
// triangulated from the keyframe's unmapped tracks and the earlier keyframes that saw the same
// tracks (TriangulatePoint gates: angle, reprojection error, in front); a local bundle
// adjustment moves the newest keyframes (5 free, 2 fixed before them, and fixed the keyframes
// elsewhere in the map that share the most of their points) and the points they see;
// observations that stay above the error gate are cut, points left with fewer than two views
// turn false, and keyframes whose points other keyframes see almost all are removed.
//
// The bundle adjustment runs in three steps so that the mapping thread holds the map lock only
// to copy the problem in and the result out: PrepareBundle (lock), SolveBundle (no lock),
// ApplyBundle (lock). The other functions expect the caller to hold the lock.

#include <optional>
#include <vector>

#include "mavis/geometry/bundle_adjustment.h"
#include "mavis/slam/map.h"
#include "mavis/slam/slam_options.h"

namespace mavis::slam::internal {

struct BundleJob {
  BundleProblem problem;
  std::vector<KeyframeId> keyframe_ids;               // one per pose
  std::vector<MapPointId> point_ids;                  // one per point
  std::vector<MapPointObservation> observation_refs;  // one per observation
  BundleReport report;
};

class LocalMapper {
 public:
  LocalMapper(const SlamOptions& options, double focal_px);

  // New points of keyframe `id`; returns how many.
  int Triangulate(Map* map, KeyframeId id) const;
  // The local window ending at the newest keyframe (all keyframes free, gauge fixed, when
  // there are only two); nullopt when there is nothing to adjust.
  std::optional<BundleJob> PrepareBundle(const Map& map) const;
  void SolveBundle(BundleJob* job) const;
  // Writes the solution back (keyframes and points that still exist) and cuts the
  // observations above the error gate; returns how many were cut.
  int ApplyBundle(const BundleJob& job, Map* map) const;
  // Removes redundant keyframes of the local window (never the first two nor the newest two);
  // returns how many.
  int CullKeyframes(Map* map) const;

 private:
  SlamOptions options_;
  double focal_px_;
};

}  // namespace mavis::slam::internal
