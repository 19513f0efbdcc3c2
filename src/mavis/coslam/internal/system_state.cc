#include "mavis/coslam/internal/system_state.h"

namespace mavis::coslam::internal {

PointId SystemState::AddPoint(const PointEstimate& estimate, MapPointState state) {
  const PointId id = next_point_id++;
  MapPoint p;
  p.id = id;
  p.estimate = estimate;
  p.machine = MapPointStateMachine(state, options.state);
  p.birth_frame = frame;
  p.last_seen_frame = frame;
  points.emplace(id, std::move(p));
  return id;
}

void SystemState::ErasePoint(PointId id) {
  points.erase(id);
  for (CameraSlot& c : cameras) {
    for (auto& [track_id, record] : c.tracks) {
      if (record.point == id) record.point = kInvalidPointId;
    }
  }
}

void SystemState::DropDanglingAssociations() {
  for (CameraSlot& c : cameras) {
    for (auto& [track_id, record] : c.tracks) {
      if (record.point != kInvalidPointId && !points.contains(record.point)) {
        record.point = kInvalidPointId;
      }
    }
  }
}

void AppendHistory(std::deque<TrackObservation>* history, const TrackObservation& obs,
                   int keep_frames) {
  history->push_back(obs);
  while (!history->empty() && history->front().frame <= obs.frame - keep_frames) {
    history->pop_front();
  }
}

}  // namespace mavis::coslam::internal
