// CreateCamera: accepted Kalibr / EuRoC spellings and the messages of every rejected input.

#include <cmath>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/cameras/camera_factory.h"

namespace mavis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

CameraParameters Params(const std::string& camera_model, const std::string& distortion_model,
                        std::vector<double> distortion = {-0.28, 0.07, 0.0002, 1.8e-5}) {
  CameraParameters p;
  p.camera_model = camera_model;
  p.distortion_model = distortion_model;
  p.intrinsics = {458.654, 457.296, 367.215, 248.375};
  p.distortion = std::move(distortion);
  p.width = 752;
  p.height = 480;
  return p;
}

std::string ModelOf(const CameraParameters& p) { return CreateCamera(p)->model_name(); }

TEST(CameraFactory, AcceptsKalibrAndEurocSpellings) {
  EXPECT_EQ(ModelOf(Params("pinhole", "radtan")), "pinhole-radtan");
  EXPECT_EQ(ModelOf(Params("pinhole", "radial-tangential")), "pinhole-radtan");
  EXPECT_EQ(ModelOf(Params("Pinhole", "RadTan")), "pinhole-radtan");
  EXPECT_EQ(ModelOf(Params("pinhole", "equidistant")), "pinhole-equi");
  EXPECT_EQ(ModelOf(Params("pinhole", "equi")), "pinhole-equi");
  EXPECT_EQ(ModelOf(Params("pinhole", "fisheye")), "pinhole-equi");
  EXPECT_EQ(ModelOf(Params("pinhole", "none", {})), "pinhole");
  EXPECT_EQ(ModelOf(Params("pinhole", "none", {0, 0, 0, 0})), "pinhole");
  EXPECT_EQ(ModelOf(Params("pinhole", "", {})), "pinhole");
}

TEST(CameraFactory, AcceptsCombinedModelNames) {
  EXPECT_EQ(ModelOf(Params("pinhole-radtan", "")), "pinhole-radtan");
  EXPECT_EQ(ModelOf(Params("pinhole-radtan", "radial-tangential")), "pinhole-radtan");
  EXPECT_EQ(ModelOf(Params("pinhole-equi", "equidistant")), "pinhole-equi");
  // CameraParameters' default distortion_model is "radtan"; the combined name overrides it.
  CameraParameters p = Params("pinhole-equi", "");
  p.distortion_model = CameraParameters{}.distortion_model;
  EXPECT_EQ(ModelOf(p), "pinhole-equi");
}

TEST(CameraFactory, KeepsTheValuesItWasGiven) {
  const CameraParameters in = Params("pinhole", "equidistant", {0.01, -0.02, 0.003, -0.0004});
  const CameraParameters out = CreateCamera(in)->parameters();
  EXPECT_EQ(out.camera_model, "pinhole");
  EXPECT_EQ(out.distortion_model, "equidistant");
  EXPECT_EQ(out.intrinsics, in.intrinsics);
  EXPECT_EQ(out.distortion, in.distortion);
  EXPECT_EQ(out.width, 752);
  EXPECT_EQ(out.height, 480);
}

TEST(CameraFactory, RejectsUnknownModels) {
  EXPECT_THAT([] { CreateCamera(Params("omni", "radtan")); },
              ThrowsMessage<InvalidOptions>(HasSubstr(
                  "unknown camera model 'omni'; known: pinhole-radtan, pinhole-equi, pinhole")));
  EXPECT_THAT([] { CreateCamera(Params("pinhole", "division")); },
              ThrowsMessage<InvalidOptions>(HasSubstr("unknown distortion model 'division'")));
  EXPECT_THAT([] { CreateCamera(Params("pinhole-equi", "radial-tangential")); },
              ThrowsMessage<InvalidOptions>(HasSubstr(
                  "camera model 'pinhole-equi' contradicts distortion model 'radial-tangential'")));
}

TEST(CameraFactory, RejectsWrongNumbersOfValues) {
  CameraParameters p = Params("pinhole", "radtan");
  p.intrinsics.pop_back();
  EXPECT_THAT([&] { CreateCamera(p); },
              ThrowsMessage<InvalidOptions>(
                  HasSubstr("pinhole-radtan needs 4 intrinsics (fu fv cu cv), got 3")));
  EXPECT_THAT(
      [] {
        CreateCamera(Params("pinhole", "radtan", {1e-3, 0, 0, 0, 0}));
      },
      ThrowsMessage<InvalidOptions>(
          HasSubstr("pinhole-radtan needs 4 distortion coefficients (k1 k2 p1 p2), got 5")));
  EXPECT_THAT(
      [] {
        CreateCamera(Params("pinhole", "equi", {0.1, 0.2}));
      },
      ThrowsMessage<InvalidOptions>(
          HasSubstr("pinhole-equi needs 4 distortion coefficients (k1 k2 k3 k4), got 2")));
  EXPECT_THAT(
      [] {
        CreateCamera(Params("pinhole", "none", {0.0, 0.1}));
      },
      ThrowsMessage<InvalidOptions>(
          HasSubstr("distortion model 'none' takes no coefficients, got 1 non-zero of 2")));
}

TEST(CameraFactory, RejectsInvalidValues) {
  CameraParameters p = Params("pinhole", "radtan");
  p.intrinsics[0] = -458.0;
  EXPECT_THAT([&] { CreateCamera(p); },
              ThrowsMessage<InvalidOptions>(HasSubstr("focal length fu = -458 must be > 0")));
  p = Params("pinhole", "equidistant");
  p.width = 0;
  EXPECT_THAT([&] { CreateCamera(p); },
              ThrowsMessage<InvalidOptions>(HasSubstr("image size 0x480 must be positive")));
  p = Params("pinhole", "radtan");
  p.intrinsics[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { CreateCamera(p); },
              ThrowsMessage<InvalidOptions>(HasSubstr("intrinsic cv = nan is not finite")));
  p = Params("pinhole", "radtan", {0.0, std::numeric_limits<double>::infinity(), 0.0, 0.0});
  EXPECT_THAT(
      [&] { CreateCamera(p); },
      ThrowsMessage<InvalidOptions>(HasSubstr("distortion coefficient 1 = inf is not finite")));
  // Every error is a UserError, which the CLI reports as one line.
  EXPECT_THROW(CreateCamera(p), UserError);
}

}  // namespace
}  // namespace mavis
