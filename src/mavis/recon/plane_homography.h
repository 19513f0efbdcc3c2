#pragma once

// The geometry of the piecewise planar depth meshes (thesis appendices "depth interpolation" and
// "homography given the plane"): on a plane the inverse depth is affine in the pixel, so inside
// a triangle it is the barycentric mix of the vertex inverse depths; the plane maps reference
// pixels to a neighbour view by the plane-induced homography.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mavis::recon {

// Pinhole intrinsics (OpenCV pixel convention: the first pixel's centre is (0, 0)).
struct Pinhole {
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0;
  Eigen::Matrix3d K() const;
  Eigen::Matrix3d Kinv() const;
  // The same camera on an image resized by `factor` (pixel centres stay centres).
  Pinhole Scaled(double factor) const;
  Eigen::Vector2d Project(const Eigen::Vector3d& p_cam) const;
  Eigen::Vector3d Ray(const Eigen::Vector2d& uv_px) const;  // (x, y, 1) at depth 1
};

// A plane n^T X = d in the reference camera frame.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 1.0;
};

// H = K_j (R_jr + t_jr n^T / d) K_r^-1 for X_j = R_jr X_r + t_jr and the plane n^T X_r = d.
// (The thesis writes R - t n^T / d for the opposite sign of d.)
Eigen::Matrix3d PlaneHomography(const Pinhole& ref, const Pinhole& other,
                                const Eigen::Matrix3d& R_other_ref,
                                const Eigen::Vector3d& t_other_ref, const Plane& plane);

// The plane through three reference pixels with their inverse depths.
Plane PlaneFromInverseDepths(const Pinhole& ref, const Eigen::Vector2d uv[3],
                             const double inverse_depth[3]);

// Barycentric coordinates of p in triangle (a, b, c); sums to 1, negative outside.
Eigen::Vector3d Barycentric(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            const Eigen::Vector2d& c, const Eigen::Vector2d& p);

// 1/z at a pixel of the plane: a u + b v + c with (a, b, c) = K^-T n / d.
double PlaneInverseDepth(const Pinhole& ref, const Plane& plane, const Eigen::Vector2d& uv_px);

}  // namespace mavis::recon
