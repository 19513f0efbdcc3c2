// Projection, unprojection and Jacobians of the three camera models, checked against OpenCV and
// numeric differentiation.

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/cameras/pinhole_equi_camera.h"
#include "mavis/cameras/pinhole_radtan_camera.h"
#include "test_cameras.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::EurocCam0;
using ::mavis::testing::EurocCam1;
using ::mavis::testing::EurocPinhole;
using ::mavis::testing::MatrixNear;
using ::mavis::testing::NumericJacobian;
using ::mavis::testing::TumViCam0;
using ::mavis::testing::WideEqui752;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

struct NamedCamera {
  std::string name;
  std::function<std::shared_ptr<const CameraModel>()> make;
};

void PrintTo(const NamedCamera& camera, std::ostream* os) { *os << camera.name; }

std::string CameraName(const ::testing::TestParamInfo<NamedCamera>& info) {
  return info.param.name;
}

template <typename Camera>
std::function<std::shared_ptr<const CameraModel>()> Maker(Camera (*f)()) {
  return [f] { return std::make_shared<const Camera>(f()); };
}

// Cameras whose every pixel has a ray in front of the camera.
const std::vector<NamedCamera>& FullFieldCameras() {
  static const std::vector<NamedCamera> cameras = {
      {"EurocCam0Radtan", Maker(&EurocCam0)},
      {"EurocCam1Radtan", Maker(&EurocCam1)},
      {"WideEqui", Maker(&WideEqui752)},
      {"Pinhole", Maker(&EurocPinhole)},
  };
  return cameras;
}

// Points in front of the camera whose pixels lie in (or just around) the image.
std::vector<Eigen::Vector3d> PointsInView(const CameraModel& camera, int num, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < num) {
    const Eigen::Vector2d uv(rng.Uniform(-0.5, camera.width() - 0.5),
                             rng.Uniform(-0.5, camera.height() - 0.5));
    Eigen::Vector3d ray;
    if (!camera.Unproject(uv, &ray)) continue;
    points.push_back(ray * rng.Uniform(0.3, 20.0));
  }
  return points;
}

class FullFieldCameraTest : public ::testing::TestWithParam<NamedCamera> {};

TEST_P(FullFieldCameraTest, UnprojectThenProjectRoundTripsOverTheWholeImage) {
  const auto camera = GetParam().make();
  double max_error_px = 0.0;
  int num_failed = 0;
  // Every pixel centre, plus the outer edges of the border pixels.
  for (double v = -0.5; v <= camera->height() - 0.5; v += (v < 0.0 ? 0.5 : 1.0)) {
    for (double u = -0.5; u <= camera->width() - 0.5; u += (u < 0.0 ? 0.5 : 1.0)) {
      const Eigen::Vector2d uv(u, v);
      Eigen::Vector3d ray;
      Eigen::Vector2d back;
      if (!camera->Unproject(uv, &ray) || !camera->Project(ray, &back)) {
        ++num_failed;
        continue;
      }
      EXPECT_EQ(ray.z(), 1.0);
      max_error_px = std::max(max_error_px, (back - uv).norm());
    }
  }
  EXPECT_EQ(num_failed, 0);
  EXPECT_LT(max_error_px, 1e-6);
  RecordProperty("max_round_trip_error_px", fmt::format("{:.3g}", max_error_px));
}

TEST_P(FullFieldCameraTest, ProjectThenUnprojectGivesTheSameRay) {
  const auto camera = GetParam().make();
  for (const Eigen::Vector3d& p : PointsInView(*camera, 500, 3)) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera->Project(p, &uv));
    Eigen::Vector3d ray;
    ASSERT_TRUE(camera->Unproject(uv, &ray));
    EXPECT_THAT(ray, MatrixNear((p / p.z()).eval(), 1e-10));
  }
}

TEST_P(FullFieldCameraTest, PointJacobianMatchesNumericDifferences) {
  const auto camera = GetParam().make();
  std::vector<Eigen::Vector3d> points = PointsInView(*camera, 200, 5);
  // On and next to the optical axis, where the equidistant model switches to its series.
  points.push_back({0.0, 0.0, 2.0});
  points.push_back({1e-12, -3e-12, 1.0});
  points.push_back({2e-8, 1e-8, 1.0});
  for (const Eigen::Vector3d& p : points) {
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(camera->Project(p, &uv, &J));
    Eigen::Vector2d uv_plain;
    ASSERT_TRUE(camera->Project(p, &uv_plain));
    EXPECT_EQ(uv, uv_plain);
    const auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      Eigen::Vector2d out;
      EXPECT_TRUE(camera->Project(x, &out));
      return out;
    };
    const Eigen::MatrixXd J_numeric = NumericJacobian(f, p, 1e-6 * p.norm());
    EXPECT_THAT(J, MatrixNear(J_numeric, 1e-6 * J_numeric.cwiseAbs().maxCoeff()))
        << "at p = " << p.transpose();
  }
}

TEST_P(FullFieldCameraTest, RejectsPointsAtOrBehindTheCamera) {
  const auto camera = GetParam().make();
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.1, 0.2, 0.0), Eigen::Vector3d(0.0, 0.0, -1.0),
        Eigen::Vector3d(0.3, -0.1, -2.0), Eigen::Vector3d(1e-12, 0.0, 1e-10),
        Eigen::Vector3d(0.0, 0.0, std::nan(""))}) {
    EXPECT_FALSE(camera->Project(p, &uv)) << p.transpose();
    EXPECT_FALSE(camera->Project(p, &uv, &J)) << p.transpose();
  }
}

TEST_P(FullFieldCameraTest, FactoryRebuildsTheSameCameraFromItsParameters) {
  const auto camera = GetParam().make();
  const auto copy = CreateCamera(camera->parameters());
  EXPECT_EQ(copy->model_name(), camera->model_name());
  EXPECT_EQ(copy->width(), camera->width());
  EXPECT_EQ(copy->height(), camera->height());
  for (const Eigen::Vector3d& p : PointsInView(*camera, 20, 9)) {
    Eigen::Vector2d a;
    Eigen::Vector2d b;
    ASSERT_TRUE(camera->Project(p, &a));
    ASSERT_TRUE(copy->Project(p, &b));
    EXPECT_EQ(a, b);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, FullFieldCameraTest, ::testing::ValuesIn(FullFieldCameras()),
                         CameraName);

// d(uv)/d(intrinsics) against differences of cameras rebuilt from perturbed parameters.
template <typename Camera>
void ExpectIntrinsicsJacobianMatchesNumeric(const Camera& camera) {
  constexpr int n = Camera::kNumIntrinsics;
  Eigen::VectorXd params(n);
  params.head<4>() = camera.intrinsics();
  if constexpr (n == 8) params.tail<4>() = camera.distortion();
  for (const Eigen::Vector3d& p : PointsInView(camera, 100, 11)) {
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J_p;
    typename Camera::IntrinsicsJacobian J;
    ASSERT_TRUE(camera.ProjectWithIntrinsicsJacobian(p, &uv, &J_p, &J));
    const auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      Eigen::Vector2d out;
      if constexpr (n == 8) {
        const Camera perturbed(x.head<4>(), x.tail<4>(), camera.width(), camera.height());
        EXPECT_TRUE(perturbed.Project(p, &out));
      } else {
        const Camera perturbed(x.head<4>(), camera.width(), camera.height());
        EXPECT_TRUE(perturbed.Project(p, &out));
      }
      return out;
    };
    const Eigen::MatrixXd J_numeric = NumericJacobian(f, params, 1e-7);
    EXPECT_THAT(J, MatrixNear(J_numeric, 1e-6 * std::max(1.0, J_numeric.cwiseAbs().maxCoeff())))
        << "at p = " << p.transpose();
  }
}

TEST(PinholeRadtanCamera, IntrinsicsJacobianMatchesNumericDifferences) {
  ExpectIntrinsicsJacobianMatchesNumeric(EurocCam0());
}

TEST(PinholeEquiCamera, IntrinsicsJacobianMatchesNumericDifferences) {
  ExpectIntrinsicsJacobianMatchesNumeric(WideEqui752());
  ExpectIntrinsicsJacobianMatchesNumeric(TumViCam0());
}

TEST(PinholeCamera, IntrinsicsJacobianMatchesNumericDifferences) {
  ExpectIntrinsicsJacobianMatchesNumeric(EurocPinhole());
}

cv::Mat ToCv(const Eigen::Matrix3d& K) {
  cv::Mat m(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.at<double>(r, c) = K(r, c);
  }
  return m;
}

std::vector<cv::Point3d> ToCv(const std::vector<Eigen::Vector3d>& points) {
  std::vector<cv::Point3d> out;
  for (const Eigen::Vector3d& p : points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

TEST(PinholeRadtanCamera, AgreesWithOpenCvProjectPoints) {
  const PinholeRadtanCamera camera = EurocCam0();
  const std::vector<Eigen::Vector3d> points = PointsInView(camera, 2000, 13);
  std::vector<cv::Point2d> expected;
  const cv::Vec4d d(camera.distortion().data());
  cv::projectPoints(ToCv(points), cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), ToCv(camera.K()), d,
                    expected);
  double max_error_px = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.Project(points[i], &uv));
    max_error_px =
        std::max(max_error_px, (uv - Eigen::Vector2d(expected[i].x, expected[i].y)).norm());
  }
  EXPECT_LT(max_error_px, 1e-9);
  RecordProperty("max_difference_px", fmt::format("{:.3g}", max_error_px));
}

TEST(PinholeEquiCamera, AgreesWithOpenCvFisheyeProjectPoints) {
  for (const PinholeEquiCamera& camera : {TumViCam0(), WideEqui752()}) {
    const std::vector<Eigen::Vector3d> points = PointsInView(camera, 2000, 17);
    std::vector<cv::Point2d> expected;
    const cv::Vec4d d(camera.distortion().data());
    cv::fisheye::projectPoints(ToCv(points), expected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                               ToCv(camera.K()), d);
    double max_error_px = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(camera.Project(points[i], &uv));
      max_error_px =
          std::max(max_error_px, (uv - Eigen::Vector2d(expected[i].x, expected[i].y)).norm());
    }
    EXPECT_LT(max_error_px, 1e-9);
    RecordProperty("max_difference_px_" + std::to_string(camera.width()),
                   fmt::format("{:.3g}", max_error_px));
  }
}

TEST(PinholeRadtanCamera, EurocLensNeverFoldsBack) {
  EXPECT_TRUE(std::isinf(EurocCam0().max_valid_r2()));
}

TEST(PinholeRadtanCamera, RejectsPointsBeyondTheFoldOfAStrongBarrelLens) {
  // r (1 - 0.5 r^2) peaks at r^2 = 2/3 with r_d = 0.5443.
  const PinholeRadtanCamera camera(Eigen::Vector4d(400, 400, 320, 240),
                                   Eigen::Vector4d(-0.5, 0.0, 0.0, 0.0), 640, 480);
  EXPECT_NEAR(camera.max_valid_r2(), 2.0 / 3.0, 1e-15);
  Eigen::Vector2d uv;
  EXPECT_TRUE(camera.Project({0.8, 0.0, 1.0}, &uv));
  EXPECT_FALSE(camera.Project({1.0, 0.0, 1.0}, &uv));  // would land back at r_d = 0.5
  EXPECT_FALSE(camera.Project({0.0, 3.0, 1.0}, &uv));  // would land on the wrong side
  Eigen::Vector3d ray;
  EXPECT_FALSE(camera.Unproject({320 + 400 * 0.56, 240}, &ray));  // beyond r_d max
  ASSERT_TRUE(camera.Unproject({320 + 400 * 0.54, 240}, &ray));   // just inside
  EXPECT_LE(ray.head<2>().squaredNorm(), 2.0 / 3.0);
  ASSERT_TRUE(camera.Project(ray, &uv));
  EXPECT_NEAR(uv.x(), 320 + 400 * 0.54, 1e-6);
}

TEST(PinholeRadtanCamera, DistortAndUndistortAreInverse) {
  const PinholeRadtanCamera camera = EurocCam0();
  Rng rng(19);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d xn(rng.Uniform(-1.0, 1.0), rng.Uniform(-0.7, 0.7));
    Eigen::Vector2d xd;
    Eigen::Vector2d back;
    ASSERT_TRUE(camera.Distort(xn, &xd));
    ASSERT_TRUE(camera.Undistort(xd, &back));
    EXPECT_THAT(back, MatrixNear(xn, 1e-12));
  }
}

TEST(PinholeEquiCamera, UnprojectsExactlyThePixelsInFrontOfTheCamera) {
  // TUM VI sees beyond 90 degrees in its corners: those pixels have no point on z = 1.
  const PinholeEquiCamera camera = TumViCam0();
  EXPECT_NEAR(camera.max_valid_theta(), std::numbers::pi / 2, 1e-5);
  const Eigen::Vector4d& k = camera.distortion();
  const auto theta_d = [&](double t) {
    const double t2 = t * t;
    return t * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
  };
  const double theta_d_85deg = theta_d(85.0 * std::numbers::pi / 180.0);
  const double theta_d_90deg = theta_d(std::numbers::pi / 2);
  int num_valid = 0;
  int num_invalid = 0;
  double max_error_px = 0.0;
  for (int v = 0; v < camera.height(); ++v) {
    for (int u = 0; u < camera.width(); ++u) {
      const Eigen::Vector2d uv(u, v);
      const Eigen::Vector4d& f = camera.intrinsics();
      const double r_d = Eigen::Vector2d((u - f[2]) / f[0], (v - f[3]) / f[1]).norm();
      Eigen::Vector3d ray;
      const bool ok = camera.Unproject(uv, &ray);
      if (r_d < theta_d_85deg) {
        EXPECT_TRUE(ok) << uv.transpose();
      }
      if (r_d > theta_d_90deg) {
        EXPECT_FALSE(ok) << uv.transpose();
      }
      if (!ok) {
        ++num_invalid;
        continue;
      }
      ++num_valid;
      Eigen::Vector2d back;
      ASSERT_TRUE(camera.Project(ray, &back));
      max_error_px = std::max(max_error_px, (back - uv).norm());
    }
  }
  EXPECT_LT(max_error_px, 1e-6);
  RecordProperty("max_round_trip_error_px", fmt::format("{:.3g}", max_error_px));
  EXPECT_GT(num_invalid, 1000);  // the four corners
  EXPECT_GT(num_valid, 200000);
}

TEST(PinholeEquiCamera, ProjectsRaysUpTo90Degrees) {
  const PinholeEquiCamera camera = TumViCam0();
  const double theta = 89.9 * std::numbers::pi / 180.0;
  Eigen::Vector2d uv;
  ASSERT_TRUE(camera.Project({std::sin(theta), 0.0, std::cos(theta)}, &uv));
  Eigen::Vector3d ray;
  ASSERT_TRUE(camera.Unproject(uv, &ray));
  EXPECT_NEAR(std::atan(ray.x()), theta, 1e-9);
}

TEST(PinholeEquiCamera, StopsAtTheFoldOfTheLensPolynomial) {
  // theta_d = theta (1 - 0.3 theta^2) peaks at theta = 1 / 0.9487 (its derivative 1 - 0.9 t^2).
  const PinholeEquiCamera camera(Eigen::Vector4d(300, 300, 320, 240),
                                 Eigen::Vector4d(-0.3, 0.0, 0.0, 0.0), 640, 480);
  EXPECT_NEAR(camera.max_valid_theta(), 1.0 / std::sqrt(0.9), 1e-12);
  Eigen::Vector2d uv;
  EXPECT_TRUE(camera.Project({std::tan(1.0), 0.0, 1.0}, &uv));
  EXPECT_FALSE(camera.Project({std::tan(1.1), 0.0, 1.0}, &uv));
  Eigen::Vector3d ray;
  EXPECT_FALSE(camera.Unproject({320 + 300 * 0.75, 240}, &ray));  // theta_d max is 0.7027
}

TEST(PinholeEquiCamera, DistortAndUndistortAreInverse) {
  const PinholeEquiCamera camera = TumViCam0();
  Rng rng(23);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d xn(rng.Uniform(-4.0, 4.0), rng.Uniform(-4.0, 4.0));
    Eigen::Vector2d xd;
    Eigen::Vector2d back;
    ASSERT_TRUE(camera.Distort(xn, &xd));
    ASSERT_TRUE(camera.Undistort(xd, &back));
    EXPECT_THAT(back, MatrixNear(xn, 1e-10 * (1.0 + xn.squaredNorm())));
  }
}

TEST(CameraModels, ConstructorsRejectInvalidParameters) {
  const Eigen::Vector4d d = Eigen::Vector4d::Zero();
  EXPECT_THAT([&] { PinholeRadtanCamera(Eigen::Vector4d(0, 400, 320, 240), d, 640, 480); },
              ThrowsMessage<InvalidOptions>(HasSubstr("focal length fu = 0 must be > 0")));
  EXPECT_THAT([&] { PinholeEquiCamera(Eigen::Vector4d(400, -1, 320, 240), d, 640, 480); },
              ThrowsMessage<InvalidOptions>(HasSubstr("focal length fv = -1 must be > 0")));
  EXPECT_THAT([&] { PinholeCamera(Eigen::Vector4d(400, 400, 320, 240), 640, 0); },
              ThrowsMessage<InvalidOptions>(HasSubstr("image size 640x0 must be positive")));
  EXPECT_THAT(
      [&] {
        PinholeRadtanCamera(Eigen::Vector4d(400, 400, 320, 240),
                            Eigen::Vector4d(0, std::numeric_limits<double>::infinity(), 0, 0), 640,
                            480);
      },
      ThrowsMessage<InvalidOptions>(HasSubstr("distortion coefficient 1 = inf is not finite")));
  EXPECT_THAT([&] { PinholeCamera(Eigen::Vector4d(400, 400, std::nan(""), 240), 640, 480); },
              ThrowsMessage<InvalidOptions>(HasSubstr("intrinsic cu = nan is not finite")));
}

TEST(PinholeCamera, FromKRejectsSkew) {
  Eigen::Matrix3d K;
  K << 400, 0, 320, 0, 410, 240, 0, 0, 1;
  const PinholeCamera camera = PinholeCamera::FromK(K, 640, 480);
  EXPECT_THAT(camera.K(), MatrixNear(K, 0.0));
  K(0, 1) = 0.5;
  EXPECT_THAT([&] { PinholeCamera::FromK(K, 640, 480); },
              ThrowsMessage<InvalidOptions>(HasSubstr("camera matrix must be")));
}

}  // namespace
}  // namespace mavis
