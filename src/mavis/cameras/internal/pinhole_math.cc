#include "mavis/cameras/internal/pinhole_math.h"

#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::internal {

Eigen::Matrix3d CameraMatrix(const Eigen::Vector4d& intrinsics) {
  Eigen::Matrix3d K;
  K << intrinsics[0], 0.0, intrinsics[2], 0.0, intrinsics[1], intrinsics[3], 0.0, 0.0, 1.0;
  return K;
}

CameraParameters PinholeParameters(std::string distortion_model, const Eigen::Vector4d& intrinsics,
                                   const Eigen::Vector4d* distortion, int width, int height) {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = std::move(distortion_model);
  p.intrinsics.assign(intrinsics.data(), intrinsics.data() + 4);
  if (distortion != nullptr) p.distortion.assign(distortion->data(), distortion->data() + 4);
  p.width = width;
  p.height = height;
  return p;
}

void CheckPinholeIntrinsics(std::string_view model, const Eigen::Vector4d& intrinsics, int width,
                            int height) {
  static constexpr const char* kNames[4] = {"fu", "fv", "cu", "cv"};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(intrinsics[i])) {
      throw InvalidOptions(
          fmt::format("{}: intrinsic {} = {} is not finite", model, kNames[i], intrinsics[i]));
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (!(intrinsics[i] > 0.0)) {
      throw InvalidOptions(
          fmt::format("{}: focal length {} = {} must be > 0", model, kNames[i], intrinsics[i]));
    }
  }
  if (width <= 0 || height <= 0) {
    throw InvalidOptions(
        fmt::format("{}: image size {}x{} must be positive", model, width, height));
  }
}

void CheckFiniteDistortion(std::string_view model, const Eigen::Vector4d& distortion) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(distortion[i])) {
      throw InvalidOptions(
          fmt::format("{}: distortion coefficient {} = {} is not finite", model, i, distortion[i]));
    }
  }
}

}  // namespace mavis::internal
