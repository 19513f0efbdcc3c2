#pragma once

// CameraModel: the interface of every camera model, named as Kalibr names them
// ("pinhole-radtan", "pinhole-equi"). Pixels follow the OpenCV convention: (0, 0) is the centre
// of the top-left pixel, u to the right, v down. Points are in the optical camera frame C
// (x right, y down, z forward), metres.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mavis {

// The parameters of a camera as calibration files state them (Kalibr camchain / EuRoC sensor.yaml).
struct CameraParameters {
  std::string camera_model = "pinhole";     // only "pinhole" projection for now
  std::string distortion_model = "radtan";  // "radtan" (EuRoC: "radial-tangential"), "equidistant"
                                            // (also "equi"), or "none"
  std::vector<double> intrinsics;           // fu, fv, cu, cv in pixels
  std::vector<double> distortion;           // radtan: k1 k2 p1 p2; equidistant: k1 k2 k3 k4
  int width = 0;                            // pixels
  int height = 0;
};

class CameraModel {
 public:
  virtual ~CameraModel() = default;

  // "pinhole-radtan", "pinhole-equi" or "pinhole" (no distortion).
  virtual std::string model_name() const = 0;
  virtual CameraParameters parameters() const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;

  // Projects p_cam to pixels. Returns false (leaving outputs unspecified) for points at or
  // behind the camera plane (z <= 1e-9) or outside the model's valid field. J_uv_p, when not
  // null, receives d(uv)/d(p_cam).
  virtual bool Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                       Eigen::Matrix<double, 2, 3>* J_uv_p = nullptr) const = 0;

  // Returns the ray through pixel uv as a point on the plane z = 1 (x/z, y/z, 1); false when
  // the distortion model cannot be inverted there.
  virtual bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* p_cam_z1) const = 0;

  bool InImage(const Eigen::Vector2d& uv, double border_px = 0.0) const {
    return uv.x() >= -0.5 + border_px && uv.y() >= -0.5 + border_px &&
           uv.x() <= width() - 0.5 - border_px && uv.y() <= height() - 0.5 - border_px;
  }
};

}  // namespace mavis
