#pragma once

// CameraView: one pinhole view of the model, the unit coverage and planning reason about.
// Intrinsics in pixels (OpenCV convention: pixel centres at integers, (0, 0) the top-left
// pixel's centre), T_world_cam with the optical frame x right, y down, z forward.
//
// Planning needs no distortion (it decides which surface a view sees, to a few pixels), so a
// calibrated lens enters here as its pinhole part.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"
#include "mavis/geometry/sparse_model.h"

namespace mavis::nbv {

struct CameraView {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pixels
  int width = 0;
  int height = 0;
  SE3d T_world_cam;

  Eigen::Vector3d center_world() const { return T_world_cam.translation(); }
  Eigen::Vector3d optical_axis_world() const {
    return T_world_cam.rotation() * Eigen::Vector3d::UnitZ();
  }
  // The pixel of p_world, or nullopt when it is behind the camera or outside the image by more
  // than margin_px (a negative margin shrinks the image).
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_world,
                                         double margin_px = 0.0) const;
  // Throws InvalidOptions when the intrinsics or the size are not positive and finite.
  void Check() const;
};

// The same intrinsics at another pose.
CameraView WithPose(const CameraView& camera, const SE3d& T_world_cam);

// R_world_cam of a camera looking along `forward_world`, its image x axis horizontal (no roll).
// Looking straight down (or up), the image x axis is `right_hint_world` projected on the image
// plane.
SO3d LookAtRotation(const Eigen::Vector3d& forward_world,
                    const Eigen::Vector3d& right_hint_world = Eigen::Vector3d::UnitY());

// T_world_cam at `position_world` looking at `target_world`.
SE3d LookAt(const Eigen::Vector3d& position_world, const Eigen::Vector3d& target_world);

// The registered images of a sparse model as views (pinhole part of each camera). Throws
// InputError when an image names a camera the model does not hold.
std::vector<CameraView> ViewsFromSparseModel(const SparseModel& model);

}  // namespace mavis::nbv
