#pragma once

// Sim3d: similarity transforms S_a_b = (s, R, t) with p_a = s R p_b + t. Used for aligning a
// monocular map to a metric frame (S_world_map) and by the Umeyama alignment.
//
// Tangent ordering is [rho; phi; sigma] with scale s = exp(sigma).

#include <Eigen/Core>

#include "mavis/geometry/se3.h"
#include "mavis/geometry/so3.h"

namespace mavis {

class Sim3d {
 public:
  using Tangent = Eigen::Matrix<double, 7, 1>;
  using Matrix7d = Eigen::Matrix<double, 7, 7>;

  Sim3d() = default;  // identity
  Sim3d(double scale, const SO3d& rotation, const Eigen::Vector3d& translation);
  explicit Sim3d(const SE3d& T) : rotation_(T.rotation()), translation_(T.translation()) {}

  static Sim3d Exp(const Tangent& xi);
  Tangent Log() const;

  // S Exp(xi) S^-1 = Exp(Adj(S) xi).
  Matrix7d Adjoint() const;

  Sim3d inverse() const;
  Sim3d operator*(const Sim3d& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const {
    return scale_ * (rotation_ * p) + translation_;
  }
  // Maps a rigid pose through the similarity: (s R Rb, s R tb + t). This is how a pose T_map_body
  // of a scaled map becomes T_world_body: the scale acts on the translation only.
  SE3d TransformPose(const SE3d& T) const;

  double scale() const { return scale_; }
  const SO3d& rotation() const { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }
  Eigen::Matrix4d matrix() const;

 private:
  double scale_ = 1.0;
  SO3d rotation_;
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
};

}  // namespace mavis
