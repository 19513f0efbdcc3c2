#include "mavis/recon/depth_maps.h"

#include <algorithm>
#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::recon {

float DepthMap::DepthAt(const Eigen::Vector2d& uv_px) const {
  const int x = static_cast<int>(std::lround(uv_px.x()));
  const int y = static_cast<int>(std::lround(uv_px.y()));
  if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) return 0.0f;
  return depth.at<float>(y, x);
}

DepthMap RasterizeDepthMesh(const DepthMesh& mesh, const Pinhole& camera, const SE3d& T_cam_world,
                            int width, int height) {
  MAVIS_CHECK(width > 0 && height > 0);
  DepthMap map;
  map.camera = camera;
  map.T_cam_world = T_cam_world;
  map.depth = cv::Mat::zeros(height, width, CV_32F);
  map.normal = cv::Mat::zeros(height, width, CV_32FC3);
  const auto& verts = mesh.mesh.vertices;
  for (std::size_t t = 0; t < mesh.mesh.triangles.size(); ++t) {
    if (!mesh.triangle_valid[t]) continue;
    const Eigen::Vector3i& tri = mesh.mesh.triangles[t];
    Eigen::Vector2d uv[3];
    double rho[3];
    bool positive = true;
    for (int k = 0; k < 3; ++k) {
      uv[k] = verts[tri[k]];
      rho[k] = mesh.inverse_depth[tri[k]];
      positive = positive && rho[k] > 0.0;
    }
    if (!positive) continue;
    const Eigen::Vector2d e1 = uv[1] - uv[0], e2 = uv[2] - uv[0];
    const double den = e1.x() * e2.y() - e2.x() * e1.y();
    if (std::abs(den) < 1e-9) continue;
    const Plane plane = PlaneFromInverseDepths(camera, uv, rho);
    if (!plane.normal.allFinite()) continue;
    const cv::Vec3f n(static_cast<float>(plane.normal.x()), static_cast<float>(plane.normal.y()),
                      static_cast<float>(plane.normal.z()));
    // The normal of PlaneFromInverseDepths points away from the camera (d > 0); flip it.
    const cv::Vec3f facing = -n;
    const int x0 =
        std::max(0, static_cast<int>(std::ceil(std::min({uv[0].x(), uv[1].x(), uv[2].x()}))));
    const int x1 = std::min(
        width - 1, static_cast<int>(std::floor(std::max({uv[0].x(), uv[1].x(), uv[2].x()}))));
    const int y0 =
        std::max(0, static_cast<int>(std::ceil(std::min({uv[0].y(), uv[1].y(), uv[2].y()}))));
    const int y1 = std::min(
        height - 1, static_cast<int>(std::floor(std::max({uv[0].y(), uv[1].y(), uv[2].y()}))));
    for (int y = y0; y <= y1; ++y) {
      float* row = map.depth.ptr<float>(y);
      cv::Vec3f* nrow = map.normal.ptr<cv::Vec3f>(y);
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - uv[0].x(), dy = y - uv[0].y();
        const double b1 = (dx * e2.y() - e2.x() * dy) / den;
        const double b2 = (e1.x() * dy - dx * e1.y()) / den;
        const double b0 = 1.0 - b1 - b2;
        if (b0 < -1e-9 || b1 < -1e-9 || b2 < -1e-9) continue;
        const double r = b0 * rho[0] + b1 * rho[1] + b2 * rho[2];
        if (r <= 0.0) continue;
        row[x] = static_cast<float>(1.0 / r);
        nrow[x] = facing;
      }
    }
  }
  return map;
}

}  // namespace mavis::recon
