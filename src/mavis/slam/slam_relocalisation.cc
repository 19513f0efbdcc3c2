// SlamSystem: tracking loss, relocalisation into the map, giving up a lost map, and map reuse
// (SaveMap / LoadMap).

#include <algorithm>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/slam/internal/slam_system_impl.h"
#include "mavis/slam/map_io.h"

namespace mavis::slam {

using internal::Clock;
using internal::kBaselineHistory;
using internal::MsSince;

void SlamSystem::Impl::DeclareLost(const std::string& reason, FrameResult* result) {
  tracks.Clear();
  ResetTrackingState();
  int num_keyframes = 0;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    num_keyframes = static_cast<int>(map.keyframes.size());
  }
  if (!map_loaded && num_keyframes < 3) {
    // A map this young is cheaper to rebuild than to relocalise into.
    Flush();
    {
      std::lock_guard<std::mutex> lock(map_mutex);
      map.Clear();
    }
    initializer.Reset();
    state = TrackingState::kInitialising;
    result->state = TrackingState::kInitialising;
    result->reason = fmt::format(
        "tracking lost with {} keyframes ({}): map discarded, "
        "initialising again",
        num_keyframes, reason);
    return;
  }
  state = TrackingState::kLost;
  result->state = TrackingState::kLost;
  result->reason = reason;
  lost_usable_s = 0.0;
  spdlog::debug("slam: lost: {}", reason);
}

void SlamSystem::Impl::GiveUpMap(const std::string& why, FrameResult* result) {
  Flush();
  int num_keyframes = 0;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    num_keyframes = static_cast<int>(map.keyframes.size());
    map.Clear();
  }
  tracks.Clear();
  initializer.Reset();
  ResetTrackingState();
  frames_since_detect = 0;
  state = TrackingState::kInitialising;
  result->state = TrackingState::kInitialising;
  result->reason = fmt::format(
      "map of {} keyframes given up after {:.1f} s lost on usable images ({}): initialising a "
      "new map",
      num_keyframes, lost_usable_s, why);
  spdlog::warn("slam: {}", result->reason);
  lost_usable_s = 0.0;
}

void SlamSystem::Impl::Relocalise(Timestamp t_ns, const cv::Mat& image, FrameResult* result) {
  const auto start = Clock::now();
  result->state = TrackingState::kLost;
  tracks.Advance(image, {});
  const cv::Mat thumbnail = internal::MakeThumbnail(image, options.thumbnail_width_px);
  std::string why;
  std::vector<internal::RelocCandidate> candidates;
  {
    std::lock_guard<std::mutex> lock(map_mutex);
    candidates = relocalizer.SelectCandidates(map, thumbnail, &why);
  }
  const internal::RelocResult reloc = relocalizer.Relocalise(image, candidates, reloc_attempts++);
  if (!reloc.success) {
    const std::string reason = candidates.empty() && reloc.image_usable ? why : reloc.reason;
    result->reason = "lost: " + reason;
    result->timings.relocalise_ms = MsSince(start);
    // Black or blank frames do not count: the camera may come back to the mapped view.
    if (reloc.image_usable) lost_usable_s += ToSeconds(frame_dt_ns);
    if (!map_loaded && options.reinit_after_lost_s > 0.0 &&
        lost_usable_s >= options.reinit_after_lost_s) {
      GiveUpMap(reason, result);
    }
    return;
  }
  tracks.Clear();
  for (size_t i = 0; i < reloc.uv_px.size(); ++i) tracks.Seed(reloc.uv_px[i], reloc.point_ids[i]);
  tracks.Detect(image);
  frames_since_detect = 0;
  ResetTrackingState();
  SetPose(t_ns, reloc.T_cam_map);
  state = TrackingState::kRelocalised;
  result->state = TrackingState::kRelocalised;
  result->pose_valid = true;
  result->T_map_cam = reloc.T_cam_map.inverse();
  result->health.num_inliers = reloc.num_inliers;
  result->health.num_mapped_tracks = static_cast<int>(reloc.uv_px.size());
  result->health.reprojection_rms_px = reloc.rms_error_px;
  result->reason = fmt::format("relocalised against keyframe {} with {} of {} matches",
                               reloc.keyframe_id, reloc.num_inliers, reloc.num_matches);
  prev_num_mapped = static_cast<int>(reloc.uv_px.size());
  // A keyframe here gives the new tracks a first view to be triangulated from.
  const KeyframeId id = InsertKeyframe(t_ns, image, result->T_map_cam);
  result->is_keyframe = true;
  HandOver(id, result);
  result->timings.relocalise_ms = MsSince(start);
}

void SlamSystem::SaveMap(std::ostream& out) const {
  impl_->Flush();
  std::lock_guard<std::mutex> lock(impl_->map_mutex);
  Map copy = impl_->map;
  copy.PurgeFalsePoints();
  WriteMap(copy, {impl_->camera->width(), impl_->camera->height()}, out);
}

void SlamSystem::LoadMap(std::istream& in) {
  Map loaded;
  const MapFileHeader header = ReadMap(in, "slam map", &loaded);
  if (header.camera_width != impl_->camera->width() ||
      header.camera_height != impl_->camera->height()) {
    throw InputError("slam map", 0,
                     fmt::format("the map was made with a {}x{} camera, this camera is {}x{}",
                                 header.camera_width, header.camera_height, impl_->camera->width(),
                                 impl_->camera->height()));
  }
  if (loaded.keyframes.empty()) throw InputError("slam map", 0, "the map has no keyframes");
  impl_->Flush();
  features::TrackId max_track_id = 0;
  for (const auto& [id, kf] : loaded.keyframes) {
    for (const KeyframeObservation& obs : kf.observations) {
      max_track_id = std::max(max_track_id, obs.track_id);
    }
  }
  {
    std::lock_guard<std::mutex> lock(impl_->map_mutex);
    impl_->map = std::move(loaded);
    impl_->map.new_track_points.clear();
  }
  impl_->tracks.ReserveIdsAbove(max_track_id);
  impl_->RecomputeBaselines();
  impl_->tracks.Clear();
  impl_->initializer.Reset();
  impl_->ResetTrackingState();
  impl_->map_loaded = true;
  impl_->maps_started = 1;
  impl_->lost_usable_s = 0.0;
  impl_->state = TrackingState::kLost;
}

}  // namespace mavis::slam
