#pragma once

// The map merge's state and its hooks into CoSlamSystem's step (map_merge.h has the method):
// which cameras observed each point since the last split, how often each point was observed,
// the latest cross-group evidence per camera pair, and the merge itself.

#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mavis/coslam/camera_grouping.h"
#include "mavis/coslam/internal/system_state.h"
#include "mavis/coslam/map_merge.h"

namespace mavis::coslam::internal {

// The evidence between two cameras of different groups at one step: camera b placed in camera
// a's group frame by PnP on a's mapped features.
struct CrossGroupEvidence {
  int num_candidates = 0;  // descriptor matches (a's map point, b's feature)
  bool ok = false;
  std::string reason;  // when not ok
  Sim3d S_a_b;         // a's group frame from b's
  int num_inliers = 0;
  double rms_px = 0.0;                             // of the inliers
  std::vector<std::pair<PointId, PointId>> pairs;  // inliers that b's group mapped too (a, b)
  double area_ratio = 0.0;                         // hull of the inlier pixels, smaller side
};

class MapMerger {
 public:
  explicit MapMerger(const MapMergeOptions& options);

  const MapMergeOptions& options() const { return options_; }

  // After the pose and classification stages: the cameras that see each point now.
  void Observe(const SystemState& s);

  // Adds the cross-group evidence (every detect_interval steps, cached in between) to the
  // grouping's overlap; s.groups still holds the previous step's groups.
  void AddEvidence(const SystemState& s, CameraOverlap* overlap);

  // After the grouping: a split restarts the per-point observer sets, a merge merges the maps.
  std::vector<MapMergeReport> OnGroups(SystemState* s, const CameraGroupingResult& previous);

  // Camera b against camera a's current static-mapped features (exposed for tests).
  CrossGroupEvidence Match(const SystemState& s, int camera_a, int camera_b) const;
  // Both ways (b in a's frame, a in b's); the one with more inliers, as S_a_b and (a, b) pairs.
  CrossGroupEvidence MatchBothWays(const SystemState& s, int camera_a, int camera_b) const;

 private:
  MapMergeReport Merge(SystemState* s, const std::vector<int>& reference,
                       const std::vector<int>& other);
  void Fuse(SystemState* s, PointId keep, PointId drop);

  MapMergeOptions options_;
  std::unordered_map<PointId, std::uint32_t> observers_;  // camera bits since the last split
  std::unordered_map<PointId, int> num_observations_;
  std::int64_t last_split_frame_ = -1;
  std::int64_t last_detection_frame_ = -1'000'000;
  std::map<std::pair<int, int>, CrossGroupEvidence> evidence_;  // (a < b)
};

}  // namespace mavis::coslam::internal
