#include "mavis/geometry/sparse_model.h"

#include <unordered_map>

#include "mavis/base/errors.h"

namespace mavis {

namespace {

// Pinhole-radtan projection (Kalibr / OpenCV: k1 k2 p1 p2), written here because geometry does
// not depend on cameras.
Eigen::Vector2d ProjectRadtan(const SparseCamera& camera, const Eigen::Vector3d& p_cam) {
  const double x = p_cam.x() / p_cam.z();
  const double y = p_cam.y() / p_cam.z();
  const double k1 = camera.radtan(0);
  const double k2 = camera.radtan(1);
  const double p1 = camera.radtan(2);
  const double p2 = camera.radtan(3);
  const double x2 = x * x;
  const double y2 = y * y;
  const double xy = x * y;
  const double r2 = x2 + y2;
  const double radial = 1.0 + r2 * (k1 + k2 * r2);
  const double xd = x * radial + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x2);
  const double yd = y * radial + p1 * (r2 + 2.0 * y2) + 2.0 * p2 * xy;
  return {camera.fx * xd + camera.cx, camera.fy * yd + camera.cy};
}

}  // namespace

const SparseCamera* SparseModel::FindCamera(std::uint32_t id) const {
  for (const SparseCamera& camera : cameras) {
    if (camera.id == id) return &camera;
  }
  return nullptr;
}

const SparseImage* SparseModel::FindImage(std::uint32_t id) const {
  for (const SparseImage& image : images) {
    if (image.id == id) return &image;
  }
  return nullptr;
}

int SparseModel::NumRegistered() const {
  int count = 0;
  for (const SparseImage& image : images) count += image.registered ? 1 : 0;
  return count;
}

double SparseModel::MeanReprojectionErrorPx() const {
  // Index once: a model holds thousands of images and a hundred thousand track elements.
  std::unordered_map<std::uint32_t, const SparseCamera*> camera_by_id;
  for (const SparseCamera& camera : cameras) camera_by_id[camera.id] = &camera;
  std::unordered_map<std::uint32_t, const SparseImage*> image_by_id;
  for (const SparseImage& image : images) image_by_id[image.id] = &image;

  double sum = 0.0;
  std::int64_t count = 0;
  for (const SparsePoint& point : points) {
    for (const TrackElement& element : point.track) {
      const auto image_it = image_by_id.find(element.image_id);
      MAVIS_CHECK(image_it != image_by_id.end(), "point {}: track names image {}, not in the model",
                  point.id, element.image_id);
      const SparseImage& image = *image_it->second;
      const auto camera_it = camera_by_id.find(image.camera_id);
      MAVIS_CHECK(camera_it != camera_by_id.end(), "image {}: camera {} is not in the model",
                  image.id, image.camera_id);
      MAVIS_CHECK(element.observation_index < image.observations.size(),
                  "point {}: observation {} of image {}, which has {}", point.id,
                  element.observation_index, image.id, image.observations.size());
      const Eigen::Vector3d p_cam = image.T_cam_world * point.point_world;
      const Eigen::Vector2d& uv = image.observations[element.observation_index].uv_px;
      sum += (ProjectRadtan(*camera_it->second, p_cam) - uv).norm();
      ++count;
    }
  }
  return count == 0 ? 0.0 : sum / static_cast<double>(count);
}

}  // namespace mavis
