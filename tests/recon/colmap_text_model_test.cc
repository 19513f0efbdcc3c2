#include "mavis/io/colmap_text_model.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/io/ply.h"
#include "mavis/recon/incremental_sfm.h"
#include "synthetic_scene.h"
#include "test_support.h"

namespace mavis::io {
namespace {

using mavis::testing::PoseNear;
using mavis::testing::TestTempDir;
using mavis::testing::WriteTestFile;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

SparseModel SyntheticModel() {
  recon::testing::SyntheticSceneOptions so;
  so.num_images = 5;
  so.num_points = 150;
  const auto scene = recon::testing::MakeSyntheticScene(so);
  SparseModel model = recon::RunIncrementalSfm(scene.problem, {}).model;
  model.cameras[0].radtan = Eigen::Vector4d(-0.1, 0.01, 1e-4, -2e-4);  // OPENCV on the way out
  return model;
}

TEST(ColmapTextModel, RoundTripKeepsEverything) {
  const SparseModel model = SyntheticModel();
  const auto dir = TestTempDir() / "colmap_round_trip";
  WriteColmapTextModel(dir, model);
  const SparseModel back = ReadColmapTextModel(dir);
  ASSERT_EQ(back.cameras.size(), model.cameras.size());
  EXPECT_NEAR(back.cameras[0].cx, model.cameras[0].cx, 1e-12);
  EXPECT_NEAR(back.cameras[0].fx, model.cameras[0].fx, 1e-12);
  EXPECT_EQ(back.cameras[0].radtan, model.cameras[0].radtan);
  ASSERT_EQ(back.images.size(), static_cast<std::size_t>(model.NumRegistered()));
  for (const SparseImage& b : back.images) {
    const SparseImage* a = model.FindImage(b.id);
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(b.name, a->name);
    EXPECT_TRUE(b.registered);
    EXPECT_THAT(b.T_cam_world, PoseNear(a->T_cam_world, 1e-12));
    ASSERT_EQ(b.observations.size(), a->observations.size());
    for (std::size_t k = 0; k < b.observations.size(); ++k) {
      EXPECT_NEAR((b.observations[k].uv_px - a->observations[k].uv_px).norm(), 0.0, 1e-9);
      EXPECT_EQ(b.observations[k].point_id, a->observations[k].point_id);
    }
  }
  ASSERT_EQ(back.points.size(), model.points.size());
  for (std::size_t k = 0; k < back.points.size(); ++k) {
    EXPECT_EQ(back.points[k].id, model.points[k].id);
    EXPECT_EQ(back.points[k].point_world, model.points[k].point_world);  // shortest exact form
    EXPECT_EQ(back.points[k].rgb, model.points[k].rgb);
    EXPECT_EQ(back.points[k].track.size(), model.points[k].track.size());
  }
  // Written again, the files are byte-identical.
  const auto dir2 = TestTempDir() / "colmap_round_trip2";
  WriteColmapTextModel(dir2, back);
  for (const char* f : {"cameras.txt", "images.txt", "points3D.txt"}) {
    std::ifstream a(dir / f), b(dir2 / f);
    const std::string sa((std::istreambuf_iterator<char>(a)), {});
    const std::string sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(sa, sb) << f;
  }
}

TEST(ColmapTextModel, ReadsColmapsOwnExample) {
  // The lines of COLMAP's documentation (pixel origin at the top-left corner).
  const auto dir = TestTempDir() / "colmap_doc";
  std::filesystem::create_directories(dir);
  WriteTestFile("colmap_doc/cameras.txt",
                "# Camera list with one line of data per camera:\n"
                "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                "# Number of cameras: 3\n"
                "1 SIMPLE_PINHOLE 3072 2304 2559.81 1536 1152\n"
                "2 PINHOLE 3072 2304 2560.56 2560.56 1536 1152\n"
                "3 SIMPLE_RADIAL 3072 2304 2559.69 1536 1152 -0.0218531\n");
  WriteTestFile("colmap_doc/images.txt",
                "# Image list with two lines of data per image:\n"
                "1 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 1 P1180141.JPG\n"
                "2362.39 248.498 1 1784.7 268.254 -1\n"
                "2 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 3 P1180142.JPG\n"
                "\n");
  WriteTestFile("colmap_doc/points3D.txt", "1 1.67241 0.292931 0.609726 115 121 122 1.33927 1 0\n");
  const SparseModel model = ReadColmapTextModel(dir);
  ASSERT_EQ(model.cameras.size(), 3u);
  EXPECT_DOUBLE_EQ(model.cameras[0].fy, 2559.81);
  EXPECT_DOUBLE_EQ(model.cameras[0].cx, 1535.5);  // OpenCV pixel centres
  EXPECT_DOUBLE_EQ(model.cameras[2].radtan[0], -0.0218531);
  ASSERT_EQ(model.images.size(), 2u);
  EXPECT_TRUE(model.images[1].observations.empty());
  EXPECT_DOUBLE_EQ(model.images[0].observations[0].uv_px.x(), 2361.89);
  EXPECT_EQ(model.points[0].track.size(), 1u);
}

TEST(ColmapTextModel, ErrorsNameFileAndLine) {
  const auto dir = TestTempDir() / "colmap_bad";
  std::filesystem::create_directories(dir);
  WriteTestFile("colmap_bad/cameras.txt", "# c\n1 PINHOLE 640 480 500 500 320\n");
  WriteTestFile("colmap_bad/images.txt", "");
  WriteTestFile("colmap_bad/points3D.txt", "");
  EXPECT_THAT([&] { ReadColmapTextModel(dir); },
              ThrowsMessage<InputError>(HasSubstr("cameras.txt:2")));
  WriteTestFile("colmap_bad/cameras.txt", "1 FISHEYE 640 480 500 500 320 240\n");
  EXPECT_THAT([&] { ReadColmapTextModel(dir); },
              ThrowsMessage<InputError>(HasSubstr("'FISHEYE' is not supported")));
  WriteTestFile("colmap_bad/cameras.txt", "1 PINHOLE 640 480 500 500 320 240\n");
  WriteTestFile("colmap_bad/images.txt", "1 1 0 0 0 0 0 0 2 a.png\n\n");
  EXPECT_THAT([&] { ReadColmapTextModel(dir); },
              ThrowsMessage<InputError>(HasSubstr("images.txt:1: column 9")));
  WriteTestFile("colmap_bad/images.txt", "1 1 0 0 0 0 0 0 1 a.png\n10 20 -1 30 40\n");
  EXPECT_THAT([&] { ReadColmapTextModel(dir); },
              ThrowsMessage<InputError>(HasSubstr("images.txt:2")));
  WriteTestFile("colmap_bad/images.txt", "1 1 0 0 0 0 0 0 1 a.png\n10 20 -1\n");
  WriteTestFile("colmap_bad/points3D.txt", "# p\n7 0 0 1 1 2 3 0.5 1 0 2 0\n");
  EXPECT_THAT([&] { ReadColmapTextModel(dir); },
              ThrowsMessage<InputError>(HasSubstr("points3D.txt:2")));
  std::filesystem::remove(dir / "points3D.txt");
  EXPECT_THAT([&] { ReadColmapTextModel(dir); },
              ThrowsMessage<InputError>(HasSubstr("points3D.txt")));
}

TEST(ColmapTextModel, SparsePlyHasColoursAndErrors) {
  const SparseModel model = SyntheticModel();
  const auto path = TestTempDir() / "sparse.ply";
  WriteSparsePly(path, model);
  const PointCloud cloud = ReadPlyPointCloud(path);
  ASSERT_EQ(cloud.size(), model.points.size());
  EXPECT_EQ(cloud.colors.size(), cloud.size());
  ASSERT_NE(cloud.field("error_px"), nullptr);
  EXPECT_NEAR((cloud.points[0] - model.points[0].point_world).norm(), 0.0, 1e-5);
}

}  // namespace
}  // namespace mavis::io
