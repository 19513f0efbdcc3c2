#pragma once

// SparseModel: the result of structure from motion and the input of multi-view stereo, as
// COLMAP's text model holds it (cameras, images with poses and 2D points, 3D points with tracks).
// Poses are T_cam_world (COLMAP's images.txt stores the same: world-to-camera).
//
// Images are referred to by file name relative to an image root the caller keeps; ids are
// COLMAP-style positive integers, kept stable on import/export. It lives in geometry (like
// PointCloud and TriangleMesh) so that io can read and write it and recon, slam and nbv can use
// it without either depending on the other; cameras are plain intrinsics for the same reason
// (cameras::MakeCamera-style conversion happens in recon).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"

namespace mavis {

// COLMAP camera models PINHOLE (fx fy cx cy), SIMPLE_RADIAL (f cx cy k), RADIAL (f cx cy k1 k2)
// and OPENCV (fx fy cx cy k1 k2 p1 p2) as one pinhole-radtan description.
struct SparseCamera {
  std::uint32_t id = 1;
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;     // pixels, OpenCV convention
  Eigen::Vector4d radtan = Eigen::Vector4d::Zero();  // k1 k2 p1 p2
};

struct SparseObservation {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  std::int64_t point_id = -1;  // -1: not triangulated
};

struct SparseImage {
  std::uint32_t id = 1;
  std::uint32_t camera_id = 1;
  std::string name;  // file name relative to the image root
  bool registered = false;
  SE3d T_cam_world;
  std::vector<SparseObservation> observations;
};

struct TrackElement {
  std::uint32_t image_id = 0;
  std::uint32_t observation_index = 0;
};

struct SparsePoint {
  std::int64_t id = 0;
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
  Eigen::Vector3<std::uint8_t> rgb{128, 128, 128};
  double error_px = 0.0;  // mean reprojection error
  std::vector<TrackElement> track;
};

struct SparseModel {
  std::vector<SparseCamera> cameras;
  std::vector<SparseImage> images;
  std::vector<SparsePoint> points;

  // nullptr when no camera / image has the id (linear search).
  const SparseCamera* FindCamera(std::uint32_t id) const;
  const SparseImage* FindImage(std::uint32_t id) const;
  int NumRegistered() const;
  // Mean pixel distance between each track element's observation and the point projected with
  // its image's pose and camera (pinhole-radtan), over all track elements of all points; 0 for
  // none. A track naming a missing image, camera or observation is a bug (MAVIS_CHECK).
  double MeanReprojectionErrorPx() const;
};

}  // namespace mavis
