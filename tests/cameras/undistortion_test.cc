// UndistortPoints, undistortion maps and the pinhole fit, against OpenCV and against projection.

#include <cmath>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/cameras/pinhole_fit.h"
#include "mavis/cameras/undistortion.h"
#include "test_cameras.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::EurocCam0;
using ::mavis::testing::MatrixNear;
using ::mavis::testing::TumViCam0;
using ::mavis::testing::WideEqui752;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

cv::Mat ToCv(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  }
  return out;
}

std::vector<Eigen::Vector2d> PixelGrid(const CameraModel& camera, int step) {
  std::vector<Eigen::Vector2d> uv;
  for (int v = 0; v < camera.height(); v += step) {
    for (int u = 0; u < camera.width(); u += step) uv.emplace_back(u, v);
  }
  return uv;
}

const SO3d kSmallRotation = SO3d::Exp(Eigen::Vector3d(0.02, -0.03, 0.01));

TEST(UndistortPoints, AgreesWithOpenCvForRadtan) {
  const PinholeRadtanCamera camera = EurocCam0();
  const std::vector<Eigen::Vector2d> uv = PixelGrid(camera, 7);
  Eigen::Matrix3d K_new;
  K_new << 380.0, 0.0, 370.0, 0.0, 381.0, 250.0, 0.0, 0.0, 1.0;
  const UndistortedPoints ours = UndistortPoints(camera, uv, K_new, kSmallRotation);
  ASSERT_EQ(ours.num_valid, static_cast<int>(uv.size()));

  std::vector<cv::Point2d> src;
  for (const Eigen::Vector2d& p : uv) src.emplace_back(p.x(), p.y());
  std::vector<cv::Point2d> expected;
  // OpenCV's default is 5 fixed-point iterations; run it to convergence.
  cv::undistortPoints(src, expected, ToCv(camera.K()), cv::Vec4d(camera.distortion().data()),
                      ToCv(kSmallRotation.matrix()), ToCv(K_new),
                      cv::TermCriteria(cv::TermCriteria::COUNT, 200, 0.0));
  double max_error_px = 0.0;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    ASSERT_TRUE(ours.valid[i]);
    max_error_px = std::max(
        max_error_px, (ours.points[i] - Eigen::Vector2d(expected[i].x, expected[i].y)).norm());
  }
  EXPECT_LT(max_error_px, 1e-9);
  RecordProperty("max_difference_px", fmt::format("{:.3g}", max_error_px));
}

TEST(UndistortPoints, AgreesWithOpenCvForEquidistant) {
  const PinholeEquiCamera camera = WideEqui752();
  const std::vector<Eigen::Vector2d> uv = PixelGrid(camera, 7);
  Eigen::Matrix3d K_new;
  K_new << 200.0, 0.0, 370.0, 0.0, 201.0, 250.0, 0.0, 0.0, 1.0;
  const UndistortedPoints ours = UndistortPoints(camera, uv, K_new, kSmallRotation);
  ASSERT_EQ(ours.num_valid, static_cast<int>(uv.size()));

  std::vector<cv::Point2d> src;
  for (const Eigen::Vector2d& p : uv) src.emplace_back(p.x(), p.y());
  std::vector<cv::Point2d> expected;
  cv::fisheye::undistortPoints(src, expected, ToCv(camera.K()),
                               cv::Vec4d(camera.distortion().data()), ToCv(kSmallRotation.matrix()),
                               ToCv(K_new), cv::TermCriteria(cv::TermCriteria::COUNT, 100, 0.0));
  double max_error_px = 0.0;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    max_error_px = std::max(
        max_error_px, (ours.points[i] - Eigen::Vector2d(expected[i].x, expected[i].y)).norm());
  }
  EXPECT_LT(max_error_px, 1e-9);
  RecordProperty("max_difference_px", fmt::format("{:.3g}", max_error_px));
}

TEST(UndistortPoints, DefaultsToNormalisedCoordinatesAndFlagsInvalidPixels) {
  const PinholeEquiCamera camera = TumViCam0();
  // (0, 0) is a corner that sees beyond 90 degrees.
  const std::vector<Eigen::Vector2d> uv = {{0.0, 0.0}, {100.0, 300.0}, {255.0, 256.0}};
  const UndistortedPoints out = UndistortPoints(camera, uv);
  ASSERT_EQ(out.points.size(), 3u);
  EXPECT_EQ(out.num_valid, 2);
  EXPECT_EQ(out.valid[0], 0);
  EXPECT_THAT(out.points[0], MatrixNear(Eigen::Vector2d::Zero().eval(), 0.0));
  for (int i = 1; i < 3; ++i) {
    EXPECT_EQ(out.valid[i], 1);
    Eigen::Vector3d ray;
    ASSERT_TRUE(camera.Unproject(uv[i], &ray));
    EXPECT_THAT(out.points[i], MatrixNear(ray.head<2>().eval(), 1e-15));
  }
}

TEST(UndistortPoints, RejectsRaysBehindTheTarget) {
  const PinholeRadtanCamera camera = EurocCam0();
  Eigen::Vector2d out;
  EXPECT_FALSE(UndistortPoint(camera, {367.0, 248.0}, Eigen::Matrix3d::Identity(),
                              SO3d::RotY(std::numbers::pi), &out));
}

TEST(UndistortionMaps, HoldTheProjectionOfEveryTargetRay) {
  for (const bool fold : {false, true}) {
    // A strong barrel lens whose model folds back at r^2 = 2/3: the wide target sees rays the
    // model cannot project. And the TUM VI fisheye, which sees all of them.
    const PinholeRadtanCamera barrel(Eigen::Vector4d(400, 400, 320, 240),
                                     Eigen::Vector4d(-0.5, 0.0, 0.0, 0.0), 640, 480);
    const PinholeEquiCamera fisheye = TumViCam0();
    const CameraModel& camera = fold ? static_cast<const CameraModel&>(barrel) : fisheye;
    const double f = fold ? 150.0 : 60.0;
    const PinholeCamera target(Eigen::Vector4d(f, f + 1.0, 300.0, 200.0), 640, 400);
    const UndistortionMaps maps = ComputeUndistortionMaps(camera, target, kSmallRotation);
    ASSERT_EQ(maps.map_x.type(), CV_32FC1);
    ASSERT_EQ(maps.map_y.type(), CV_32FC1);
    ASSERT_EQ(maps.map_x.size(), cv::Size(640, 400));
    const SO3d R_cam_target = kSmallRotation.inverse();
    int num_invalid = 0;
    int num_in_image = 0;
    int num_checked = 0;
    for (int v = 0; v < target.height(); v += 3) {
      for (int u = 0; u < target.width(); u += 3) {
        Eigen::Vector3d ray;
        ASSERT_TRUE(target.Unproject({u, v}, &ray));
        Eigen::Vector2d uv;
        const Eigen::Vector2d map(maps.map_x.at<float>(v, u), maps.map_y.at<float>(v, u));
        ++num_checked;
        if (camera.Project(R_cam_target * ray, &uv)) {
          EXPECT_THAT(map, MatrixNear(uv, 1e-3 * std::max(1.0, uv.norm() / 1000.0)))
              << u << " " << v;
          if (camera.InImage(uv)) ++num_in_image;
        } else {
          ++num_invalid;
          EXPECT_THAT(map, MatrixNear(Eigen::Vector2d(-1, -1), 0.0));
        }
      }
    }
    EXPECT_EQ(num_invalid > 0, fold);
    EXPECT_NEAR(maps.valid_fraction, static_cast<double>(num_in_image) / num_checked, 0.01);
    EXPECT_LT(maps.valid_fraction, 1.0);  // both targets are wider than their camera
  }
}

TEST(UndistortionMaps, AgreeWithOpenCvInitUndistortRectifyMap) {
  const Eigen::Matrix3d R = kSmallRotation.matrix();
  {
    const PinholeRadtanCamera camera = EurocCam0();
    const PinholeCamera target(Eigen::Vector4d(400.0, 401.0, 370.0, 250.0), 752, 480);
    const UndistortionMaps maps = ComputeUndistortionMaps(camera, target, kSmallRotation);
    cv::Mat map_x;
    cv::Mat map_y;
    cv::initUndistortRectifyMap(ToCv(camera.K()), cv::Vec4d(camera.distortion().data()), ToCv(R),
                                ToCv(target.K()), cv::Size(752, 480), CV_32FC1, map_x, map_y);
    EXPECT_LT(cv::norm(maps.map_x, map_x, cv::NORM_INF), 1e-3);
    EXPECT_LT(cv::norm(maps.map_y, map_y, cv::NORM_INF), 1e-3);
  }
  {
    const PinholeEquiCamera camera = WideEqui752();
    const PinholeCamera target(Eigen::Vector4d(250.0, 251.0, 370.0, 250.0), 752, 480);
    const UndistortionMaps maps = ComputeUndistortionMaps(camera, target, kSmallRotation);
    cv::Mat map_x;
    cv::Mat map_y;
    cv::fisheye::initUndistortRectifyMap(ToCv(camera.K()), cv::Vec4d(camera.distortion().data()),
                                         ToCv(R), ToCv(target.K()), cv::Size(752, 480), CV_32FC1,
                                         map_x, map_y);
    EXPECT_LT(cv::norm(maps.map_x, map_x, cv::NORM_INF), 1e-3);
    EXPECT_LT(cv::norm(maps.map_y, map_y, cv::NORM_INF), 1e-3);
  }
}

// A smooth pattern painted on the rays of the camera frame: wavelength ~0.5 on z = 1, which the
// fisheye compresses to ~18 px at 70 degrees off-axis.
double Pattern(const Eigen::Vector3d& p_cam) {
  const double x = p_cam.x() / p_cam.z();
  const double y = p_cam.y() / p_cam.z();
  return 128.0 + 90.0 * std::sin(12.0 * x + 0.3) * std::cos(11.0 * y - 0.2);
}

TEST(UndistortionMaps, RemapRendersWhatTheTargetCameraSees) {
  for (const bool equi : {false, true}) {
    const PinholeRadtanCamera radtan = EurocCam0();
    const PinholeEquiCamera fisheye = WideEqui752();
    const CameraModel& camera = equi ? static_cast<const CameraModel&>(fisheye) : radtan;
    // The distorted image the camera would take of the pattern.
    cv::Mat source(camera.height(), camera.width(), CV_32FC1);
    for (int v = 0; v < camera.height(); ++v) {
      for (int u = 0; u < camera.width(); ++u) {
        Eigen::Vector3d ray;
        ASSERT_TRUE(camera.Unproject({u, v}, &ray));
        source.at<float>(v, u) = static_cast<float>(Pattern(ray));
      }
    }
    const PinholeCamera target = FitPinholeCamera(camera, {}, kSmallRotation);
    const UndistortionMaps maps = ComputeUndistortionMaps(camera, target, kSmallRotation);
    EXPECT_EQ(maps.valid_fraction, 1.0);
    cv::Mat rendered;
    cv::remap(source, rendered, maps.map_x, maps.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar(-1000));
    const SO3d R_cam_target = kSmallRotation.inverse();
    double sum_error = 0.0;
    double max_error = 0.0;
    for (int v = 0; v < target.height(); ++v) {
      for (int u = 0; u < target.width(); ++u) {
        Eigen::Vector3d ray;
        ASSERT_TRUE(target.Unproject({u, v}, &ray));
        const double error = std::abs(rendered.at<float>(v, u) - Pattern(R_cam_target * ray));
        sum_error += error;
        max_error = std::max(max_error, error);
      }
    }
    const double mean_error = sum_error / (target.width() * target.height());
    // Bilinear interpolation leaves a few hundredths of a grey level on average (measured
    // 0.016 radtan, 0.051 equi; max 0.08, 0.41); a map off by one pixel would give ~2.
    EXPECT_LT(mean_error, 0.15) << (equi ? "equi" : "radtan");
    EXPECT_LT(max_error, 1.0) << (equi ? "equi" : "radtan");
    RecordProperty(equi ? "equi_mean_max_error" : "radtan_mean_max_error",
                   fmt::format("{:.3g}", mean_error) + " " + fmt::format("{:.3g}", max_error));
  }
}

// Every target pixel of the balance-0 pinhole has a source pixel (a ray inside the image), and
// the target is the largest such camera: its field touches the image border or the angle limit.
void ExpectAllTargetPixelsValid(const CameraModel& camera, const PinholeCamera& target,
                                const SO3d& R_target_cam, double max_angle_deg) {
  const UndistortionMaps maps = ComputeUndistortionMaps(camera, target, R_target_cam);
  EXPECT_EQ(maps.valid_fraction, 1.0) << camera.model_name();
  double min_x, max_x, min_y, max_y;
  cv::minMaxLoc(maps.map_x, &min_x, &max_x);
  cv::minMaxLoc(maps.map_y, &min_y, &max_y);
  EXPECT_GE(min_x, -1e-3);
  EXPECT_LE(max_x, camera.width() - 1 + 1e-3);
  EXPECT_GE(min_y, -1e-3);
  EXPECT_LE(max_y, camera.height() - 1 + 1e-3);
  double max_corner_angle_deg = 0.0;
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(target.width() - 1, 0),
        Eigen::Vector2d(0, target.height() - 1),
        Eigen::Vector2d(target.width() - 1, target.height() - 1)}) {
    Eigen::Vector3d ray;
    ASSERT_TRUE(target.Unproject(corner, &ray));
    max_corner_angle_deg =
        std::max(max_corner_angle_deg, std::atan(ray.head<2>().norm()) * 180.0 / std::numbers::pi);
  }
  EXPECT_TRUE(min_x < 1.0 || max_x > camera.width() - 2.0 || min_y < 1.0 ||
              max_y > camera.height() - 2.0 || max_corner_angle_deg > max_angle_deg - 0.5)
      << camera.model_name() << " maps to [" << min_x << ", " << max_x << "] x [" << min_y << ", "
      << max_y << "], corner rays up to " << max_corner_angle_deg << " deg";
}

// Every source pixel of the balance-1 pinhole lands in the target image.
void ExpectAllSourcePixelsKept(const CameraModel& camera, const PinholeCamera& target,
                               const SO3d& R_target_cam, double max_angle_deg) {
  const double cos_max = std::cos(max_angle_deg * std::numbers::pi / 180.0);
  int num_kept = 0;
  int num_considered = 0;
  for (const Eigen::Vector2d& uv : PixelGrid(camera, 3)) {
    Eigen::Vector3d ray;
    if (!camera.Unproject(uv, &ray)) continue;
    const Eigen::Vector3d p = R_target_cam * ray;
    if (p.z() < cos_max * p.norm() + 1e-9) continue;
    ++num_considered;
    Eigen::Vector2d uv_target;
    ASSERT_TRUE(target.Project(p, &uv_target));
    if (uv_target.x() >= -1e-6 && uv_target.y() >= -1e-6 &&
        uv_target.x() <= target.width() - 1 + 1e-6 && uv_target.y() <= target.height() - 1 + 1e-6) {
      ++num_kept;
    }
  }
  EXPECT_EQ(num_kept, num_considered) << camera.model_name();
}

TEST(FitPinholeCamera, BalanceZeroCropsAndBalanceOneKeepsEverything) {
  const PinholeRadtanCamera radtan = EurocCam0();
  const PinholeEquiCamera wide = WideEqui752();
  const PinholeEquiCamera tumvi = TumViCam0();
  for (const CameraModel* camera : std::vector<const CameraModel*>{&radtan, &wide, &tumvi}) {
    for (const SO3d& R : {SO3d(), kSmallRotation}) {
      PinholeFitOptions options;
      const PinholeCamera inner = FitPinholeCamera(*camera, options, R);
      EXPECT_EQ(inner.width(), camera->width());
      EXPECT_EQ(inner.height(), camera->height());
      EXPECT_EQ(inner.intrinsics()[0], inner.intrinsics()[1]);  // same_focal
      ExpectAllTargetPixelsValid(*camera, inner, R, options.max_field_angle_deg);

      options.balance = 1.0;
      const PinholeCamera outer = FitPinholeCamera(*camera, options, R);
      ExpectAllSourcePixelsKept(*camera, outer, R, options.max_field_angle_deg);

      options.balance = 0.5;
      const PinholeCamera middle = FitPinholeCamera(*camera, options, R);
      EXPECT_GT(inner.intrinsics()[0], middle.intrinsics()[0]);
      EXPECT_GT(middle.intrinsics()[0], outer.intrinsics()[0]);
    }
  }
}

TEST(FitPinholeCamera, HonoursSizeCentringAndFieldScale) {
  const PinholeRadtanCamera camera = EurocCam0();
  PinholeFitOptions options;
  options.width = 640;
  options.height = 400;
  options.centre_principal_point = true;
  options.same_focal = false;
  const PinholeCamera centred = FitPinholeCamera(camera, options);
  EXPECT_EQ(centred.width(), 640);
  EXPECT_EQ(centred.height(), 400);
  EXPECT_DOUBLE_EQ(centred.intrinsics()[2], 319.5);
  EXPECT_DOUBLE_EQ(centred.intrinsics()[3], 199.5);
  ExpectAllTargetPixelsValid(camera, centred, SO3d(), options.max_field_angle_deg);

  options.fov_scale = 2.0;
  const PinholeCamera wider = FitPinholeCamera(camera, options);
  EXPECT_NEAR(wider.intrinsics()[0], 0.5 * centred.intrinsics()[0], 1e-9);
  EXPECT_NEAR(wider.intrinsics()[1], 0.5 * centred.intrinsics()[1], 1e-9);
}

TEST(FitPinholeCamera, RejectsInvalidOptions) {
  PinholeFitOptions options;
  options.balance = 1.5;
  EXPECT_THAT([&] { FitPinholeCamera(EurocCam0(), options); },
              ThrowsMessage<InvalidOptions>(HasSubstr("balance = 1.5, must be <= 1")));
  options = {};
  options.max_field_angle_deg = 90.0;
  EXPECT_THAT([&] { options.Check(); },
              ThrowsMessage<InvalidOptions>(HasSubstr("max_field_angle_deg")));
  // A target frame looking sideways sees nothing of the camera.
  EXPECT_THAT([&] { FitPinholeCamera(EurocCam0(), {}, SO3d::RotY(std::numbers::pi / 2)); },
              ThrowsMessage<InvalidOptions>(HasSubstr("optical axis is more than 75 deg")));
}

}  // namespace
}  // namespace mavis
