#pragma once

// Dynamic-point detection by the epipolar test over a track's recent frames (CoSLAM's
// detectDynamicFeaturePoints, thesis notes 3.2 step 3).
//
// A static scene point seen at two instants satisfies the epipolar constraint of the two camera
// poses; a moving one in general does not. Every observation of the track in the last
// max_frames frames (any camera) is tested against each observation of the current (latest)
// frame; a past observation "breaks" the constraint if its epipolar distance in the current image
// is >= max_epipolar_error_px for any current observation. The track is dynamic if more than
// outlier_count_threshold past observations break it, and needs at least min_frames frames to be
// judged. Pairs taken at the same instant (two cameras, one frame) are never tested: a moving
// point is one 3D point at one instant and satisfies their constraint. Pairs without baseline
// (no epipolar geometry) are skipped. A point moving inside the epipolar plane is invisible to
// this test; the reprojection test of the map-point classification catches it.
//
// The distance is measured on the z = 1 plane of the current camera (so distortion is handled by
// Unproject) and scaled to pixels by the camera's mean focal length.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"

namespace mavis::coslam {

struct DynamicPointCheckOptions {
  int max_frames = 20;                 // window of recent frames, current one included
  int min_frames = 5;                  // fewer frames in the window: not judged
  int outlier_count_threshold = 3;     // dynamic if more than this many observations break it
  double max_epipolar_error_px = 6.0;  // break threshold
  double after_merge_factor = 5.0;     // threshold multiplier in the frames after a group merge

  void Check() const;  // throws InvalidOptions naming the field
};

// One observation of a track: which camera, which frame, where, and the camera's pose then.
struct TrackObservation {
  int camera_index = 0;  // into the cameras span
  std::int64_t frame = 0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // pixels
  SE3d T_world_cam;
};

enum class DynamicCheckVerdict { kTooShort, kStatic, kDynamic };

struct DynamicCheckResult {
  DynamicCheckVerdict verdict = DynamicCheckVerdict::kTooShort;
  int num_frames = 0;    // distinct frames in the window
  int num_tested = 0;    // past observations with a usable epipolar geometry
  int num_outliers = 0;  // of those, how many break the constraint
  double max_error_px = 0.0;
};

// Epipolar distance (pixels, in b's image) of observation a from b: the distance of b's ray on
// b's z = 1 plane to the epipolar line of a's ray, times b's mean focal length. Returns a negative
// value when there is no epipolar geometry (no baseline) or a ray cannot be unprojected.
double EpipolarDistancePx(const CameraModel& camera_a, const TrackObservation& a,
                          const CameraModel& camera_b, const TrackObservation& b);

// Judges one track. observations need not be sorted. cameras[i] must be non-null for every
// camera_index used; an index out of range throws InputError.
DynamicCheckResult CheckDynamicTrack(std::span<const TrackObservation> observations,
                                     std::span<const CameraModel* const> cameras,
                                     const DynamicPointCheckOptions& options,
                                     bool after_merge = false);

}  // namespace mavis::coslam
