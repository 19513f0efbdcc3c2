#include "mavis/cameras/camera_factory.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/cameras/pinhole_equi_camera.h"
#include "mavis/cameras/pinhole_radtan_camera.h"

namespace mavis {

namespace {

enum class Distortion { kNone, kRadtan, kEqui, kUnknown };

std::string Lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

Distortion ParseDistortion(const std::string& name) {
  if (name == "radtan" || name == "radial-tangential" || name == "plumb_bob") {
    return Distortion::kRadtan;
  }
  if (name == "equidistant" || name == "equi" || name == "fisheye" || name == "kannala-brandt") {
    return Distortion::kEqui;
  }
  if (name == "none" || name.empty()) return Distortion::kNone;
  return Distortion::kUnknown;
}

const char* ModelName(Distortion d) {
  switch (d) {
    case Distortion::kRadtan:
      return "pinhole-radtan";
    case Distortion::kEqui:
      return "pinhole-equi";
    default:
      return "pinhole";
  }
}

Distortion ResolveDistortion(const CameraParameters& p) {
  const std::string camera = Lower(p.camera_model);
  const std::string distortion = Lower(p.distortion_model);
  Distortion from_name;
  if (camera == "pinhole") {
    from_name = ParseDistortion(distortion);
    if (from_name == Distortion::kUnknown) {
      throw InvalidOptions(
          fmt::format("unknown distortion model '{}' for camera model 'pinhole'; known: radtan "
                      "(radial-tangential), equidistant (equi, fisheye), none",
                      p.distortion_model));
    }
    return from_name;
  }
  if (camera == "pinhole-radtan") {
    from_name = Distortion::kRadtan;
  } else if (camera == "pinhole-equi" || camera == "pinhole-equidistant") {
    from_name = Distortion::kEqui;
  } else {
    throw InvalidOptions(fmt::format(
        "unknown camera model '{}'; known: pinhole-radtan, pinhole-equi, pinhole", p.camera_model));
  }
  // "radtan" is CameraParameters' default, so a caller that only set camera_model gets it.
  const Distortion stated = ParseDistortion(distortion);
  if (!distortion.empty() && distortion != "radtan" && stated != from_name) {
    throw InvalidOptions(fmt::format("camera model '{}' contradicts distortion model '{}'",
                                     p.camera_model, p.distortion_model));
  }
  return from_name;
}

}  // namespace

std::shared_ptr<const CameraModel> CreateCamera(const CameraParameters& p) {
  const Distortion distortion = ResolveDistortion(p);
  const char* model = ModelName(distortion);
  if (p.intrinsics.size() != 4) {
    throw InvalidOptions(
        fmt::format("{} needs 4 intrinsics (fu fv cu cv), got {}", model, p.intrinsics.size()));
  }
  for (std::size_t i = 0; i < p.distortion.size(); ++i) {
    if (!std::isfinite(p.distortion[i])) {
      throw InvalidOptions(fmt::format("{}: distortion coefficient {} = {} is not finite", model, i,
                                       p.distortion[i]));
    }
  }
  const Eigen::Vector4d intrinsics(p.intrinsics[0], p.intrinsics[1], p.intrinsics[2],
                                   p.intrinsics[3]);
  if (distortion == Distortion::kNone) {
    const auto num_nonzero =
        std::count_if(p.distortion.begin(), p.distortion.end(), [](double d) { return d != 0.0; });
    if (num_nonzero > 0) {
      throw InvalidOptions(
          fmt::format("distortion model '{}' takes no coefficients, got {} non-zero of {}",
                      p.distortion_model.empty() ? "none" : p.distortion_model, num_nonzero,
                      p.distortion.size()));
    }
    return std::make_shared<const PinholeCamera>(intrinsics, p.width, p.height);
  }
  if (p.distortion.size() != 4) {
    throw InvalidOptions(fmt::format(
        "{} needs 4 distortion coefficients ({}), got {}", model,
        distortion == Distortion::kRadtan ? "k1 k2 p1 p2" : "k1 k2 k3 k4", p.distortion.size()));
  }
  const Eigen::Vector4d coefficients(p.distortion[0], p.distortion[1], p.distortion[2],
                                     p.distortion[3]);
  if (distortion == Distortion::kRadtan) {
    return std::make_shared<const PinholeRadtanCamera>(intrinsics, coefficients, p.width, p.height);
  }
  return std::make_shared<const PinholeEquiCamera>(intrinsics, coefficients, p.width, p.height);
}

}  // namespace mavis
