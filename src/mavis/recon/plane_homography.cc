#include "mavis/recon/plane_homography.h"

#include "mavis/base/errors.h"

namespace mavis::recon {

Eigen::Matrix3d Pinhole::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Matrix3d Pinhole::Kinv() const {
  Eigen::Matrix3d k;
  k << 1.0 / fx, 0, -cx / fx, 0, 1.0 / fy, -cy / fy, 0, 0, 1;
  return k;
}

Pinhole Pinhole::Scaled(double factor) const {
  // Pixel centre u maps to (u + 0.5) * factor - 0.5.
  return {fx * factor, fy * factor, (cx + 0.5) * factor - 0.5, (cy + 0.5) * factor - 0.5};
}

Eigen::Vector2d Pinhole::Project(const Eigen::Vector3d& p_cam) const {
  return {fx * p_cam.x() / p_cam.z() + cx, fy * p_cam.y() / p_cam.z() + cy};
}

Eigen::Vector3d Pinhole::Ray(const Eigen::Vector2d& uv_px) const {
  return {(uv_px.x() - cx) / fx, (uv_px.y() - cy) / fy, 1.0};
}

Eigen::Matrix3d PlaneHomography(const Pinhole& ref, const Pinhole& other,
                                const Eigen::Matrix3d& R_other_ref,
                                const Eigen::Vector3d& t_other_ref, const Plane& plane) {
  MAVIS_CHECK(plane.d != 0.0, "plane through the camera centre has no homography");
  // On the plane n^T X / d = 1, so X_j = R X + t (n^T X / d).
  return other.K() * (R_other_ref + t_other_ref * plane.normal.transpose() / plane.d) * ref.Kinv();
}

Plane PlaneFromInverseDepths(const Pinhole& ref, const Eigen::Vector2d uv[3],
                             const double inverse_depth[3]) {
  Eigen::Vector3d X[3];
  for (int k = 0; k < 3; ++k) X[k] = ref.Ray(uv[k]) / inverse_depth[k];
  Plane plane;
  plane.normal = (X[1] - X[0]).cross(X[2] - X[0]).normalized();
  plane.d = plane.normal.dot(X[0]);
  if (plane.d < 0.0) {  // normal towards the camera: n^T X = d with d > 0 seen from behind
    plane.normal = -plane.normal;
    plane.d = -plane.d;
  }
  return plane;
}

Eigen::Vector3d Barycentric(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            const Eigen::Vector2d& c, const Eigen::Vector2d& p) {
  const Eigen::Vector2d v0 = b - a, v1 = c - a, v2 = p - a;
  const double den = v0.x() * v1.y() - v1.x() * v0.y();
  MAVIS_CHECK(den != 0.0, "degenerate triangle");
  const double beta = (v2.x() * v1.y() - v1.x() * v2.y()) / den;
  const double gamma = (v0.x() * v2.y() - v2.x() * v0.y()) / den;
  return {1.0 - beta - gamma, beta, gamma};
}

double PlaneInverseDepth(const Pinhole& ref, const Plane& plane, const Eigen::Vector2d& uv_px) {
  return plane.normal.dot(ref.Ray(uv_px)) / plane.d;
}

}  // namespace mavis::recon
