#include "mavis/coslam/internal/system_state.h"

#include <algorithm>

#include "mavis/geometry/triangulation.h"

namespace mavis::coslam::internal {

SystemState::~SystemState() {
  if (pending_bundle && pending_bundle->result.valid()) pending_bundle->result.wait();
}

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

bool PlausiblePoint(const CoSlamOptions& o, const Eigen::Vector3d& p_world,
                    std::span<const SE3d> T_cam_world, double min_angle_deg) {
  if (!p_world.allFinite()) return false;
  std::vector<Eigen::Vector3d> centres;
  centres.reserve(T_cam_world.size());
  for (const SE3d& T : T_cam_world) {
    const Eigen::Vector3d c = T.inverse().translation();
    const double d = (p_world - c).norm();
    if (d < o.min_point_distance_m || d > o.max_point_distance_m) return false;
    centres.push_back(c);
  }
  if (min_angle_deg <= 0.0) return true;
  double max_angle = 0.0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    for (std::size_t j = i + 1; j < centres.size(); ++j) {
      max_angle = std::max(max_angle, TriangulationAngleDeg(centres[i], centres[j], p_world));
    }
  }
  return max_angle >= min_angle_deg;
}

void AppendHistory(std::deque<TrackObservation>* history, const TrackObservation& obs,
                   int keep_frames) {
  history->push_back(obs);
  while (!history->empty() && history->front().frame <= obs.frame - keep_frames) {
    history->pop_front();
  }
}

}  // namespace mavis::coslam::internal
