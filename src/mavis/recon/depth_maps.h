#pragma once

// Depth maps from the solved depth meshes: every valid triangle is rasterised with its
// barycentric inverse depth (exact for its plane), with the plane normal per pixel.

#include <opencv2/core.hpp>

#include "mavis/geometry/se3.h"
#include "mavis/recon/inverse_depth_mesh.h"
#include "mavis/recon/plane_homography.h"

namespace mavis::recon {

struct DepthMap {
  cv::Mat depth;   // CV_32F metres along the optical axis; 0 = no depth
  cv::Mat normal;  // CV_32FC3 unit normals in the camera frame, facing the camera
  Pinhole camera;  // of this map's pixels
  SE3d T_cam_world;
  int width() const { return depth.cols; }
  int height() const { return depth.rows; }
  // Depth at the nearest pixel of uv; 0 outside or where there is none.
  float DepthAt(const Eigen::Vector2d& uv_px) const;
};

// Rasterises the valid triangles of `mesh` (vertices in the pixels of `camera`).
DepthMap RasterizeDepthMesh(const DepthMesh& mesh, const Pinhole& camera, const SE3d& T_cam_world,
                            int width, int height);

}  // namespace mavis::recon
