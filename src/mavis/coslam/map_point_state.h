#pragma once

// The map-point state machine of CoSLAM (mapPointsClassify, thesis notes 3.2 step 5). Each map
// point is static, dynamic, uncertain or false; each frame the classifier gathers evidence about
// it (the tests themselves - triangulation, Mahalanobis reprojection - live with the mapper) and
// this machine applies the transitions:
//  - static: an outlier of pose estimation becomes uncertain (CoSLAM's poseUpdate);
//  - uncertain + new: static if the static re-triangulation fits every view; else dynamic if the
//    current-frame multi-view triangulation is consistent and well conditioned; else false;
//  - uncertain + old: dynamic if consistent (and well conditioned); else, with more than 2 views,
//    dynamic if consistent once the worst view is removed; else false;
//  - dynamic: back to static after it moved little for more than static_after_frames frames and
//    passes the static test; uncertain if its current triangulation is inconsistent;
//  - uncertain or dynamic points seen by only one camera are false (nothing can triangulate a
//    moving point from one view);
//  - false is final.
// A static point is "local" during its first local_static_frames frames as static.

#include <cstdint>

namespace mavis::coslam {

enum class MapPointState { kStatic, kDynamic, kUncertain, kFalse };

const char* ToString(MapPointState state);

struct MapPointStateOptions {
  int new_point_frames = 1;      // an uncertain point is "new" within this many frames of birth
  int local_static_frames = 30;  // static but "local" for this many frames
  int static_after_frames = 50;  // dynamic -> static after moving little this long

  void Check() const;  // throws InvalidOptions naming the field
};

// What the classifier found about one point in the current frame.
struct MapPointEvidence {
  int num_cameras = 0;                    // cameras seeing the point now
  int num_views = 0;                      // views used by the multi-view triangulation
  bool pose_inlier = true;                // passed the Mahalanobis gate of pose estimation
  bool static_consistent = false;         // static triangulation: every view within 1 sigma
  bool dynamic_consistent = false;        // current-frame triangulation: every view within 1 sigma
  bool consistent_without_worst = false;  // the same after removing the worst view
  bool well_conditioned = true;  // sqrt(trace cov) <= 0.2 x distance and in front of the cameras
  bool moved_little = false;     // displacement since the last frame below the noise
};

enum class TransitionReason {
  kNone,               // state kept
  kPoseOutlier,        // static -> uncertain
  kStaticTest,         // uncertain (new) -> static, or dynamic -> static
  kDynamicConsistent,  // uncertain -> dynamic
  kWorstViewRemoved,   // uncertain (old) -> dynamic after dropping the worst view
  kInconsistent,       // uncertain -> false, or dynamic -> uncertain
  kSingleCamera,       // uncertain / dynamic -> false
};

class MapPointStateMachine {
 public:
  explicit MapPointStateMachine(MapPointState initial = MapPointState::kUncertain,
                                const MapPointStateOptions& options = {});

  // Applies one frame of evidence; returns why the state changed (kNone if it did not).
  TransitionReason Update(const MapPointEvidence& evidence);

  MapPointState state() const { return state_; }
  bool is_local_static() const {
    return state_ == MapPointState::kStatic && frames_in_state_ <= options_.local_static_frames;
  }
  int age_frames() const { return age_frames_; }
  int frames_in_state() const { return frames_in_state_; }
  int little_motion_frames() const { return little_motion_frames_; }

 private:
  void Enter(MapPointState state);

  MapPointStateOptions options_;
  MapPointState state_;
  int age_frames_ = 0;  // updates since creation
  int frames_in_state_ = 0;
  int little_motion_frames_ = 0;  // consecutive, while dynamic
};

}  // namespace mavis::coslam
