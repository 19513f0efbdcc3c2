#include "mavis/coslam/map_point_state.h"

#include "mavis/base/errors.h"

namespace mavis::coslam {

const char* ToString(MapPointState state) {
  switch (state) {
    case MapPointState::kStatic:
      return "static";
    case MapPointState::kDynamic:
      return "dynamic";
    case MapPointState::kUncertain:
      return "uncertain";
    case MapPointState::kFalse:
      return "false";
  }
  return "unknown";
}

void MapPointStateOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(new_point_frames, 1);
  MAVIS_CHECK_OPTION_GE(local_static_frames, 0);
  MAVIS_CHECK_OPTION_GE(static_after_frames, 1);
}

MapPointStateMachine::MapPointStateMachine(MapPointState initial,
                                           const MapPointStateOptions& options)
    : options_(options), state_(initial) {
  options_.Check();
}

void MapPointStateMachine::Enter(MapPointState state) {
  state_ = state;
  frames_in_state_ = 0;
  little_motion_frames_ = 0;
}

TransitionReason MapPointStateMachine::Update(const MapPointEvidence& e) {
  ++age_frames_;
  ++frames_in_state_;
  TransitionReason reason = TransitionReason::kNone;
  switch (state_) {
    case MapPointState::kFalse:
      break;
    case MapPointState::kStatic:
      if (!e.pose_inlier) reason = TransitionReason::kPoseOutlier;
      break;
    case MapPointState::kUncertain: {
      if (e.num_cameras <= 1) {
        reason = TransitionReason::kSingleCamera;
        break;
      }
      const bool is_new = age_frames_ <= options_.new_point_frames;
      if (is_new && e.static_consistent) {
        reason = TransitionReason::kStaticTest;
      } else if (e.dynamic_consistent && e.well_conditioned) {
        reason = TransitionReason::kDynamicConsistent;
      } else if (!is_new && e.num_views > 2 && e.consistent_without_worst && e.well_conditioned) {
        reason = TransitionReason::kWorstViewRemoved;
      } else {
        reason = TransitionReason::kInconsistent;
      }
      break;
    }
    case MapPointState::kDynamic:
      if (e.num_cameras <= 1) {
        reason = TransitionReason::kSingleCamera;
        break;
      }
      little_motion_frames_ = e.moved_little ? little_motion_frames_ + 1 : 0;
      if (little_motion_frames_ > options_.static_after_frames && e.static_consistent) {
        reason = TransitionReason::kStaticTest;
      } else if (!e.dynamic_consistent || !e.well_conditioned) {
        reason = TransitionReason::kInconsistent;
      }
      break;
  }

  switch (reason) {
    case TransitionReason::kNone:
      break;
    case TransitionReason::kPoseOutlier:
      Enter(MapPointState::kUncertain);
      break;
    case TransitionReason::kStaticTest:
      Enter(MapPointState::kStatic);
      break;
    case TransitionReason::kDynamicConsistent:
    case TransitionReason::kWorstViewRemoved:
      Enter(MapPointState::kDynamic);
      break;
    case TransitionReason::kInconsistent:
      Enter(state_ == MapPointState::kDynamic ? MapPointState::kUncertain : MapPointState::kFalse);
      break;
    case TransitionReason::kSingleCamera:
      Enter(MapPointState::kFalse);
      break;
  }
  return reason;
}

}  // namespace mavis::coslam
