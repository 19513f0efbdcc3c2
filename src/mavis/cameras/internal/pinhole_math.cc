#include "mavis/cameras/internal/pinhole_math.h"

#include <cmath>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::internal {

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
