#include "mavis/slam/map.h"

#include <algorithm>

namespace mavis::slam {

void Keyframe::IndexTracks() {
  track_index.clear();
  track_index.reserve(observations.size());
  for (int i = 0; i < static_cast<int>(observations.size()); ++i) {
    if (observations[i].track_id != features::kInvalidTrackId) {
      track_index[observations[i].track_id] = i;
    }
  }
}

int Keyframe::FindTrack(features::TrackId id) const {
  const auto it = track_index.find(id);
  return it == track_index.end() ? -1 : it->second;
}

void Map::Clear() {
  keyframes.clear();
  points.clear();
  new_track_points.clear();
  next_keyframe_id = 1;
  next_point_id = 1;
}

int Map::NumGoodPoints() const {
  int n = 0;
  for (const auto& [id, point] : points) n += point.good() ? 1 : 0;
  return n;
}

const MapPoint* Map::FindPoint(MapPointId id) const {
  const auto it = points.find(id);
  return it == points.end() ? nullptr : &it->second;
}

MapPoint* Map::FindPoint(MapPointId id) {
  const auto it = points.find(id);
  return it == points.end() ? nullptr : &it->second;
}

Keyframe* Map::FindKeyframe(KeyframeId id) {
  const auto it = keyframes.find(id);
  return it == keyframes.end() ? nullptr : &it->second;
}

const Keyframe* Map::FindKeyframe(KeyframeId id) const {
  const auto it = keyframes.find(id);
  return it == keyframes.end() ? nullptr : &it->second;
}

void Map::SetPointFalse(MapPointId id) {
  MapPoint* point = FindPoint(id);
  if (point == nullptr) return;
  for (const MapPointObservation& obs : point->observations) {
    Keyframe* kf = FindKeyframe(obs.keyframe_id);
    if (kf != nullptr && obs.index < static_cast<int>(kf->observations.size()) &&
        kf->observations[obs.index].point_id == id) {
      kf->observations[obs.index].point_id = kInvalidMapPointId;
    }
  }
  point->observations.clear();
  point->state = MapPointState::kFalse;
}

void Map::RemoveObservation(KeyframeId keyframe_id, int index) {
  Keyframe* kf = FindKeyframe(keyframe_id);
  if (kf == nullptr || index < 0 || index >= static_cast<int>(kf->observations.size())) return;
  const MapPointId point_id = kf->observations[index].point_id;
  kf->observations[index].point_id = kInvalidMapPointId;
  MapPoint* point = FindPoint(point_id);
  if (point == nullptr) return;
  auto& obs = point->observations;
  obs.erase(std::remove_if(obs.begin(), obs.end(),
                           [&](const MapPointObservation& o) {
                             return o.keyframe_id == keyframe_id && o.index == index;
                           }),
            obs.end());
  if (obs.size() < 2) SetPointFalse(point_id);
}

void Map::RemoveKeyframe(KeyframeId id) {
  Keyframe* kf = FindKeyframe(id);
  if (kf == nullptr) return;
  for (int i = 0; i < static_cast<int>(kf->observations.size()); ++i) {
    if (kf->observations[i].point_id != kInvalidMapPointId) RemoveObservation(id, i);
  }
  keyframes.erase(id);
}

void Map::PurgeFalsePoints() {
  for (auto it = points.begin(); it != points.end();) {
    it = it->second.good() ? std::next(it) : points.erase(it);
  }
}

}  // namespace mavis::slam
