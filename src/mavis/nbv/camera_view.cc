#include "mavis/nbv/camera_view.h"

#include <cmath>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "mavis/base/errors.h"

namespace mavis::nbv {

std::optional<Eigen::Vector2d> CameraView::Project(const Eigen::Vector3d& p_world,
                                                   double margin_px) const {
  const Eigen::Vector3d p_cam = T_world_cam.inverse() * p_world;
  if (p_cam.z() <= 1e-9) return std::nullopt;
  const Eigen::Vector2d uv(fx * p_cam.x() / p_cam.z() + cx, fy * p_cam.y() / p_cam.z() + cy);
  if (uv.x() < -0.5 - margin_px || uv.y() < -0.5 - margin_px || uv.x() > width - 0.5 + margin_px ||
      uv.y() > height - 0.5 + margin_px) {
    return std::nullopt;
  }
  return uv;
}

void CameraView::Check() const {
  MAVIS_CHECK_OPTION_GT(fx, 0.0);
  MAVIS_CHECK_OPTION_GT(fy, 0.0);
  MAVIS_CHECK_OPTION_GT(width, 0);
  MAVIS_CHECK_OPTION_GT(height, 0);
  if (!std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(cx) || !std::isfinite(cy) ||
      !T_world_cam.translation().allFinite()) {
    throw InvalidOptions("invalid camera view: intrinsics and pose must be finite");
  }
}

CameraView WithPose(const CameraView& camera, const SE3d& T_world_cam) {
  CameraView view = camera;
  view.T_world_cam = T_world_cam;
  return view;
}

SO3d LookAtRotation(const Eigen::Vector3d& forward_world, const Eigen::Vector3d& right_hint_world) {
  MAVIS_CHECK(forward_world.norm() > 0.0, "look direction must not be zero");
  const Eigen::Vector3d z = forward_world.normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  // Within ~0.6 degrees of the vertical the horizon no longer defines "right".
  if (x.norm() < 1e-2) x = right_hint_world - right_hint_world.dot(z) * z;
  MAVIS_CHECK(x.norm() > 1e-9, "right hint is parallel to the look direction");
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return SO3d::FromMatrix(R);
}

SE3d LookAt(const Eigen::Vector3d& position_world, const Eigen::Vector3d& target_world) {
  return SE3d(LookAtRotation(target_world - position_world), position_world);
}

std::vector<CameraView> ViewsFromSparseModel(const SparseModel& model) {
  std::vector<CameraView> views;
  for (const SparseImage& image : model.images) {
    if (!image.registered) continue;
    const SparseCamera* camera = model.FindCamera(image.camera_id);
    if (camera == nullptr) {
      throw InputError("sparse model", 0,
                       fmt::format("image {} ('{}') names camera {}, which the model does not hold",
                                   image.id, image.name, image.camera_id));
    }
    CameraView view{.fx = camera->fx,
                    .fy = camera->fy,
                    .cx = camera->cx,
                    .cy = camera->cy,
                    .width = camera->width,
                    .height = camera->height,
                    .T_world_cam = image.T_cam_world.inverse()};
    views.push_back(view);
  }
  return views;
}

}  // namespace mavis::nbv
