#include "mavis/recon/sfm_problem.h"

#include <opencv2/calib3d.hpp>

#include "mavis/base/errors.h"

namespace mavis::recon {

void SfmProblem::CheckConsistent() const {
  const int num_images = static_cast<int>(images.size());
  for (const SfmImage& image : images) {
    MAVIS_CHECK(image.camera_index >= 0 && image.camera_index < static_cast<int>(cameras.size()),
                "image {} camera {}", image.name, image.camera_index);
    MAVIS_CHECK(image.colors.empty() || image.colors.size() == image.uv_px.size(), "image {}",
                image.name);
    MAVIS_CHECK(image.descriptors.empty() ||
                    (image.descriptors.rows == static_cast<int>(image.uv_px.size()) &&
                     image.descriptors.type() == CV_32F && image.descriptors.isContinuous()),
                "image {} descriptors", image.name);
  }
  for (const ImagePairMatches& pair : pairs) {
    MAVIS_CHECK(pair.image1 >= 0 && pair.image1 < num_images && pair.image2 >= 0 &&
                    pair.image2 < num_images && pair.image1 != pair.image2,
                "pair {} {}", pair.image1, pair.image2);
    const int n1 = static_cast<int>(images[pair.image1].uv_px.size());
    const int n2 = static_cast<int>(images[pair.image2].uv_px.size());
    for (const FeatureMatch& m : pair.inliers) {
      MAVIS_CHECK(m.feature1 >= 0 && m.feature1 < n1 && m.feature2 >= 0 && m.feature2 < n2,
                  "match {} {} of pair {} {}", m.feature1, m.feature2, pair.image1, pair.image2);
    }
  }
}

std::vector<Eigen::Vector2d> NormalizePoints(const SparseCamera& camera,
                                             std::span<const Eigen::Vector2d> uv_px) {
  std::vector<Eigen::Vector2d> x(uv_px.size());
  if (camera.radtan.isZero()) {
    for (std::size_t i = 0; i < uv_px.size(); ++i) {
      x[i] = Eigen::Vector2d((uv_px[i].x() - camera.cx) / camera.fx,
                             (uv_px[i].y() - camera.cy) / camera.fy);
    }
    return x;
  }
  if (uv_px.empty()) return x;
  std::vector<cv::Point2d> in(uv_px.size()), out;
  for (std::size_t i = 0; i < uv_px.size(); ++i) in[i] = {uv_px[i].x(), uv_px[i].y()};
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const cv::Vec4d dist(camera.radtan[0], camera.radtan[1], camera.radtan[2], camera.radtan[3]);
  cv::undistortPoints(in, out, K, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-10));
  for (std::size_t i = 0; i < uv_px.size(); ++i) x[i] = Eigen::Vector2d(out[i].x, out[i].y);
  return x;
}

Eigen::Vector2d ProjectToPixels(const SparseCamera& camera, const Eigen::Vector3d& p_cam) {
  const double x = p_cam.x() / p_cam.z();
  const double y = p_cam.y() / p_cam.z();
  double xd = x, yd = y;
  if (!camera.radtan.isZero()) {
    const double k1 = camera.radtan[0], k2 = camera.radtan[1];
    const double p1 = camera.radtan[2], p2 = camera.radtan[3];
    const double r2 = x * x + y * y;
    const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  }
  return {camera.fx * xd + camera.cx, camera.fy * yd + camera.cy};
}

}  // namespace mavis::recon
