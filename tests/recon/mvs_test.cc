// Unit tests of the linear mesh MVS: constrained Delaunay, plane geometry, the linear step on a
// synthetic textured plane, fusion and the bad inputs of ReconstructDense.

#include <cmath>
#include <random>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "mavis/base/errors.h"
#include "mavis/recon/constrained_delaunay.h"
#include "mavis/recon/dense_reconstruction.h"
#include "mavis/recon/depth_fusion.h"
#include "mavis/recon/depth_maps.h"
#include "mavis/recon/inverse_depth_mesh.h"
#include "mavis/recon/linear_mvs.h"
#include "mavis/recon/plane_homography.h"

namespace mavis::recon {
namespace {

bool HasEdge(const PlanarMesh& m, int a, int b) {
  for (const Eigen::Vector3i& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int u = t[k], v = t[(k + 1) % 3];
      if ((u == a && v == b) || (u == b && v == a)) return true;
    }
  }
  return false;
}

TEST(ConstrainedDelaunayTest, ConstraintEdgesArePresent) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  std::vector<Eigen::Vector2d> points = {{0, 0}, {100, 0}, {100, 100}, {0, 100}};
  for (int i = 0; i < 200; ++i) points.emplace_back(u(rng), u(rng));
  // Long constraints that an unconstrained Delaunay triangulation would not contain.
  points.emplace_back(5, 50.5);   // 204
  points.emplace_back(95, 49.5);  // 205
  points.emplace_back(20, 10.3);  // 206
  points.emplace_back(30, 90.7);  // 207
  const std::vector<std::pair<int, int>> constraints = {{204, 205}, {206, 207}};
  const PlanarMesh mesh = BuildConstrainedDelaunay(points, constraints);
  // The two constraints cross once: one vertex is added there and each constraint is a chain
  // of triangulation edges through it (and through any input point lying on it).
  ASSERT_EQ(mesh.vertices.size(), points.size() + 1);
  const Eigen::Vector2d x = mesh.vertices.back();
  EXPECT_NEAR((x - points[204]).x() * (points[205] - points[204]).y() -
                  (x - points[204]).y() * (points[205] - points[204]).x(),
              0.0, 1e-6);
  const int ix = static_cast<int>(mesh.vertices.size()) - 1;
  EXPECT_TRUE(HasEdge(mesh, 204, ix));
  EXPECT_TRUE(HasEdge(mesh, ix, 205));
  EXPECT_TRUE(HasEdge(mesh, 206, ix));
  EXPECT_TRUE(HasEdge(mesh, ix, 207));
  EXPECT_EQ(mesh.num_constraint_edges, 4);
  int constrained_interior = 0;
  for (const InteriorEdge& e : mesh.interior_edges) constrained_interior += e.constrained;
  EXPECT_EQ(constrained_interior, 4);
  // Euler: a triangulated convex polygon with n vertices and h hull vertices has 2n - h - 2
  // triangles; the hull is the 4 corners.
  EXPECT_EQ(mesh.triangles.size(), 2 * mesh.vertices.size() - 4 - 2);
}

TEST(ConstrainedDelaunayTest, DuplicatePointsMapToTheFirst) {
  const std::vector<Eigen::Vector2d> points = {{0, 0}, {1, 0}, {0, 1}, {1, 0}};
  const PlanarMesh mesh = BuildConstrainedDelaunay(points, {{0, 3}});
  ASSERT_EQ(mesh.triangles.size(), 1u);
  std::set<int> used(mesh.triangles[0].data(), mesh.triangles[0].data() + 3);
  EXPECT_EQ(used, (std::set<int>{0, 1, 2}));
}

const Pinhole kCamera{300.0, 300.0, 159.5, 119.5};

// A slanted plane z = z0 + a x + b y in the reference frame.
struct TestPlane {
  double z0 = 5.0, a = 0.3, b = -0.2;
  double InverseDepth(const Eigen::Vector2d& uv) const {
    const Eigen::Vector3d r = kCamera.Ray(uv);
    return (1.0 - a * r.x() - b * r.y()) / z0;
  }
  Plane AsPlane() const {
    // -a x - b y + z = z0
    const Eigen::Vector3d n(-a, -b, 1.0);
    return {n.normalized(), z0 / n.norm()};
  }
};

TEST(PlaneHomographyTest, MatchesDirectProjection) {
  const TestPlane tp;
  const Plane plane = tp.AsPlane();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d(0.2, 1.0, -0.3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(-0.4, 0.1, 0.05);
  const Pinhole other{280.0, 285.0, 150.0, 125.0};
  const Eigen::Matrix3d H = PlaneHomography(kCamera, other, R, t, plane);
  for (const Eigen::Vector2d& uv :
       {Eigen::Vector2d(10, 20), Eigen::Vector2d(160, 120), Eigen::Vector2d(300, 220)}) {
    const Eigen::Vector3d X = kCamera.Ray(uv) / tp.InverseDepth(uv);
    EXPECT_NEAR(plane.normal.dot(X), plane.d, 1e-9);
    const Eigen::Vector2d direct = other.Project(R * X + t);
    const Eigen::Vector3d h = H * Eigen::Vector3d(uv.x(), uv.y(), 1.0);
    EXPECT_NEAR((h.head<2>() / h.z() - direct).norm(), 0.0, 1e-9);
  }
}

TEST(InverseDepthTest, InterpolationIsExactOnAPlane) {
  const TestPlane tp;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(0.0, 319.0), uy(0.0, 239.0);
  std::vector<DepthAnchor> anchors;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector2d uv(ux(rng), uy(rng));
    anchors.push_back({uv, tp.InverseDepth(uv)});
  }
  DepthMesh mesh = BuildDepthMesh(320, 240, anchors, {}, {});
  for (std::size_t v = 0; v < mesh.mesh.vertices.size(); ++v) {
    mesh.inverse_depth[v] = tp.InverseDepth(mesh.mesh.vertices[v]);
  }
  int checked = 0;
  for (std::size_t t = 0; t < mesh.mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.mesh.triangles[t];
    const Eigen::Vector2d c = (mesh.mesh.vertices[tri[0]] + mesh.mesh.vertices[tri[1]] +
                               2.0 * mesh.mesh.vertices[tri[2]]) /
                              4.0;
    const Eigen::Vector3d beta = Barycentric(mesh.mesh.vertices[tri[0]], mesh.mesh.vertices[tri[1]],
                                             mesh.mesh.vertices[tri[2]], c);
    EXPECT_NEAR(InterpolateInverseDepth(mesh, static_cast<int>(t), beta), tp.InverseDepth(c),
                1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 40);
  // The plane through three vertices is the test plane, and rasterised depths are exact.
  const DepthMap map = RasterizeDepthMesh(mesh, kCamera, SE3d(), 320, 240);
  EXPECT_EQ(cv::countNonZero(map.depth), 320 * 240);
  for (const cv::Point p : {cv::Point(0, 0), cv::Point(200, 100), cv::Point(319, 239)}) {
    EXPECT_NEAR(map.depth.at<float>(p), 1.0 / tp.InverseDepth({p.x, p.y}), 1e-5);
  }
  const cv::Vec3f n = map.normal.at<cv::Vec3f>(100, 100);
  EXPECT_NEAR(Eigen::Vector3d(n[0], n[1], n[2]).dot(-tp.AsPlane().normal), 1.0, 1e-5);
}

// Smooth random texture on the plane, a function of the plane's own coordinates (x, y).
double Texture(double x, double y) {
  double v = 0.5;
  const double f[5][4] = {{7.1, 3.3, 0.0, 0.12},
                          {-4.2, 9.7, 1.0, 0.1},
                          {13.0, -11.0, 2.0, 0.08},
                          {21.0, 17.0, 0.5, 0.06},
                          {-29.0, 23.0, 1.5, 0.05}};
  for (const auto& w : f) v += w[3] * std::sin(w[0] * x + w[1] * y + w[2]);
  return std::clamp(v, 0.0, 1.0);
}

// Renders the test plane seen by a camera at T_cam_ref (X_cam = R X_ref + t).
cv::Mat RenderPlane(const TestPlane& tp, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  cv::Mat image(240, 320, CV_8UC1);
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d centre_ref = -Rt * t;
  const Plane plane = tp.AsPlane();
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const Eigen::Vector3d dir = Rt * kCamera.Ray({x, y});
      const double s = (plane.d - plane.normal.dot(centre_ref)) / plane.normal.dot(dir);
      const Eigen::Vector3d X = centre_ref + s * dir;
      image.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::lround(255.0 * Texture(X.x(), X.y())));
    }
  }
  return image;
}

struct PlaneScene {
  TestPlane plane;
  ImagePyramid ref;
  std::vector<ImagePyramid> others;
  std::vector<NeighborView> neighbors;
  std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> poses;
};

PlaneScene MakePlaneScene() {
  PlaneScene s;
  s.ref = MakeImagePyramid(
      RenderPlane(s.plane, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()), 2);
  s.poses = {{Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.5, 0.0, 0.0)},
             {Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix(),
              Eigen::Vector3d(0.0, 0.4, 0.1)},
             {Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.4, -0.2, 0.0)}};
  s.others.reserve(s.poses.size());
  for (const auto& [R, t] : s.poses)
    s.others.push_back(MakeImagePyramid(RenderPlane(s.plane, R, t), 2));
  for (std::size_t j = 0; j < s.poses.size(); ++j) {
    s.neighbors.push_back({&s.others[j], kCamera, s.poses[j].first, s.poses[j].second});
  }
  return s;
}

double MedianRelativeDepthError(const DepthMesh& mesh, const TestPlane& tp) {
  std::vector<double> e;
  for (std::size_t v = 0; v < mesh.mesh.vertices.size(); ++v) {
    const Eigen::Vector2d uv = mesh.mesh.vertices[v];
    if (uv.x() < 40 || uv.y() < 40 || uv.x() > 280 || uv.y() > 200) continue;  // well inside
    e.push_back(std::abs(tp.InverseDepth(uv) / mesh.inverse_depth[v] - 1.0));
  }
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

TEST(LinearMvsTest, OneStepRecoversThePlaneDepth) {
  const PlaneScene s = MakePlaneScene();
  DepthMesh mesh = BuildDepthMesh(320, 240, {}, {}, {.grid_spacing_px = 20.0});
  // Start 4 % too far everywhere (about 1.6 px of disparity for the 0.5 m baseline).
  for (std::size_t v = 0; v < mesh.mesh.vertices.size(); ++v) {
    mesh.inverse_depth[v] = s.plane.InverseDepth(mesh.mesh.vertices[v]) / 1.04;
  }
  LinearMvsOptions options;
  options.smooth_weight = 0.0;  // the photo-consistency step alone
  const double before = MedianRelativeDepthError(mesh, s.plane);
  const LinearMvsSummary summary = LinearMvsStep(s.ref, kCamera, s.neighbors, 0, &mesh, options);
  const double after = MedianRelativeDepthError(mesh, s.plane);
  EXPECT_NEAR(before, 0.04, 1e-6);
  EXPECT_LT(after, 0.01) << "one Gauss-Newton step from 4 % off";
  EXPECT_LT(summary.final_photo_rmse, summary.initial_photo_rmse);
}

TEST(LinearMvsTest, SolveFromAnchorsReachesSubPercentDepth) {
  const PlaneScene s = MakePlaneScene();
  // Five anchors 3 % off (SfM noise), the rest from the image.
  std::vector<DepthAnchor> anchors;
  for (const Eigen::Vector2d& uv :
       {Eigen::Vector2d(60, 50), Eigen::Vector2d(260, 60), Eigen::Vector2d(160, 120),
        Eigen::Vector2d(70, 190), Eigen::Vector2d(250, 180)}) {
    anchors.push_back({uv, s.plane.InverseDepth(uv) * (uv.x() < 160 ? 1.03 : 0.97)});
  }
  DepthMesh mesh = BuildDepthMesh(320, 240, anchors, {}, {.grid_spacing_px = 20.0});
  LinearMvsOptions options;
  options.anchor_weight = 0.5;
  const LinearMvsSummary summary = SolveLinearMvs(s.ref, kCamera, s.neighbors, &mesh, options);
  EXPECT_LT(MedianRelativeDepthError(mesh, s.plane), 0.005);
  EXPECT_LT(summary.final_photo_rmse, 0.02);
  EXPECT_GT(summary.valid_triangle_fraction, 0.8);
}

DepthMap PlaneMap(const TestPlane& tp, const SE3d& T_cam_world) {
  DepthMap map;
  map.camera = kCamera;
  map.T_cam_world = T_cam_world;
  map.depth = cv::Mat::zeros(240, 320, CV_32F);
  map.normal = cv::Mat::zeros(240, 320, CV_32FC3);
  const Plane plane = tp.AsPlane();
  const SE3d T_world_cam = T_cam_world.inverse();
  // The plane is given in the world frame here; intersect each pixel ray with it.
  const Eigen::Vector3d c = T_world_cam.translation();
  const Eigen::Vector3d n_cam = T_cam_world.rotation().matrix() * -plane.normal;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      const Eigen::Vector3d dir = T_world_cam.rotation().matrix() * kCamera.Ray({x, y});
      const double s = (plane.d - plane.normal.dot(c)) / plane.normal.dot(dir);
      map.depth.at<float>(y, x) = static_cast<float>(s);
      map.normal.at<cv::Vec3f>(y, x) = cv::Vec3f(n_cam.x(), n_cam.y(), n_cam.z());
    }
  }
  return map;
}

TEST(DepthFusionTest, KeepsConsistentPixelsAndDropsOutliers) {
  const TestPlane tp;
  std::vector<DepthMap> maps = {PlaneMap(tp, SE3d()),
                                PlaneMap(tp, SE3d(SO3d(), Eigen::Vector3d(-0.5, 0.0, 0.0))),
                                PlaneMap(tp, SE3d(SO3d(), Eigen::Vector3d(0.0, 0.5, 0.0)))};
  // A 5 % wrong patch in the first map.
  maps[0].depth(cv::Rect(100, 80, 40, 40)) *= 1.05f;
  FusionOptions options;
  options.min_consistent_views = 2;
  options.pixel_step = 1;
  FusionSummary summary;
  const PointCloud cloud = FuseDepthMaps(maps, {{1, 2}, {0, 2}, {0, 1}}, {}, options, &summary);
  // Pixels of map 0 in the wrong patch fail; pixels of maps 1 and 2 that look at it through
  // map 0 keep their other agreeing view only and fail too (2 needed).
  const Plane plane = tp.AsPlane();
  int off_plane = 0;
  for (const Eigen::Vector3d& p : cloud.points) {
    off_plane += std::abs(plane.normal.dot(p) - plane.d) > 1e-3 ? 1 : 0;
  }
  EXPECT_EQ(off_plane, 0);
  EXPECT_LE(summary.num_consistent, summary.num_candidates - 1600);
  EXPECT_GT(summary.num_consistent, summary.num_candidates / 2);
  ASSERT_EQ(cloud.normals.size(), cloud.size());
  EXPECT_NEAR(cloud.normals[0].dot(-plane.normal), 1.0, 1e-5);
}

SparseModel TwoViewModel(int shared_points) {
  SparseModel model;
  SparseCamera cam;
  cam.width = 320;
  cam.height = 240;
  cam.fx = cam.fy = 300;
  cam.cx = 159.5;
  cam.cy = 119.5;
  model.cameras.push_back(cam);
  for (int i = 0; i < 2; ++i) {
    SparseImage image;
    image.id = i + 1;
    image.name = i == 0 ? "a.png" : "b.png";
    image.registered = true;
    image.T_cam_world = SE3d(SO3d(), Eigen::Vector3d(-0.5 * i, 0, 0));
    model.images.push_back(image);
  }
  for (int p = 0; p < 30; ++p) {
    SparsePoint point;
    point.id = p + 1;
    point.point_world = Eigen::Vector3d(0.1 * (p % 6) - 0.3, 0.1 * (p / 6) - 0.2, 5.0);
    for (int i = 0; i < 2; ++i) {
      if (i == 1 && p >= shared_points) continue;
      SparseImage& image = model.images[i];
      point.track.push_back({image.id, static_cast<std::uint32_t>(image.observations.size())});
      image.observations.push_back({Eigen::Vector2d::Zero(), point.id});
    }
    model.points.push_back(point);
  }
  return model;
}

TEST(DenseReconstructionTest, BadInputsHaveClearMessages) {
  const cv::Mat image(240, 320, CV_8UC1, cv::Scalar(100));
  DenseOptions options;
  options.min_neighbors = 1;
  SparseModel one = TwoViewModel(30);
  one.images.pop_back();
  try {
    ReconstructDense(one, {image}, options);
    FAIL() << "one image";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least two registered images"), std::string::npos)
        << e.what();
  }
  try {
    ReconstructDense(TwoViewModel(0), {image, image}, options);
    FAIL() << "no overlap";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("without overlap"), std::string::npos) << e.what();
  }
  try {
    ReconstructDense(TwoViewModel(30), {image, cv::Mat(100, 100, CV_8UC1)}, options);
    FAIL() << "wrong size";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.png"), std::string::npos) << e.what();
  }
  options.max_neighbors = 0;
  EXPECT_THROW(ReconstructDense(TwoViewModel(30), {image, image}, options), InvalidOptions);
}

}  // namespace
}  // namespace mavis::recon

namespace mavis::recon {
namespace {

TEST(DenseReconstructionTest, ReusesTheDepthMapsOfUnchangedViews) {
  const TestPlane tp;
  const std::vector<Eigen::Vector3d> t_cam_world = {
      {0.0, 0.0, 0.0}, {-0.5, 0.0, 0.0}, {0.4, -0.2, 0.0}};
  SparseModel model;
  SparseCamera cam;
  cam.width = 320;
  cam.height = 240;
  cam.fx = cam.fy = 300;
  cam.cx = 159.5;
  cam.cy = 119.5;
  model.cameras.push_back(cam);
  std::vector<cv::Mat> images;
  for (std::size_t i = 0; i < t_cam_world.size(); ++i) {
    SparseImage image;
    image.id = static_cast<std::uint32_t>(i + 1);
    image.name = fmt::format("{}.png", i);
    image.registered = true;
    image.T_cam_world = SE3d(SO3d(), t_cam_world[i]);
    model.images.push_back(image);
    images.push_back(RenderPlane(tp, Eigen::Matrix3d::Identity(), t_cam_world[i]));
  }
  // Sparse points on the plane, seen by every view.
  for (int p = 0; p < 64; ++p) {
    const Eigen::Vector2d uv(70.0 + 25.0 * (p % 8), 40.0 + 22.0 * (p / 8));
    SparsePoint point;
    point.id = p + 1;
    point.point_world = kCamera.Ray(uv) / tp.InverseDepth(uv);
    for (SparseImage& image : model.images) {
      point.track.push_back({image.id, static_cast<std::uint32_t>(image.observations.size())});
      image.observations.push_back({Eigen::Vector2d::Zero(), point.id});
    }
    model.points.push_back(point);
  }
  DenseOptions options;
  options.build_surface = false;
  options.keep_depth_maps = true;
  options.num_threads = 1;
  const DenseResult first = ReconstructDense(model, images, options);
  ASSERT_EQ(first.num_solved_images(), 3);
  for (const DepthMeshStats& s : first.images) EXPECT_FALSE(s.reused);
  ASSERT_GT(first.fused_points.size(), 1000u);

  const DenseResult second = ReconstructDense(model, images, options, {}, &first.depth_maps);
  for (const DepthMeshStats& s : second.images) EXPECT_TRUE(s.reused);
  EXPECT_EQ(second.fused_points.size(), first.fused_points.size());
  for (std::size_t i = 0; i < first.depth_maps.size(); ++i) {
    EXPECT_EQ(cv::norm(first.depth_maps[i].depth, second.depth_maps[i].depth, cv::NORM_INF), 0.0);
  }

  // A view whose pose moved by more than reuse_max_translation_m is solved again; one that moved
  // by less keeps its map (and the map its own pose).
  SparseModel moved = model;
  moved.images[2].T_cam_world = SE3d(SO3d(), t_cam_world[2] + Eigen::Vector3d(0.05, 0.0, 0.0));
  const DenseResult third = ReconstructDense(moved, images, options, {}, &first.depth_maps);
  EXPECT_TRUE(third.images[0].reused);
  EXPECT_TRUE(third.images[1].reused);
  EXPECT_FALSE(third.images[2].reused);
  EXPECT_TRUE(third.images[2].solved);
  moved.images[2].T_cam_world = SE3d(SO3d(), t_cam_world[2] + Eigen::Vector3d(0.002, 0.0, 0.0));
  const DenseResult fourth = ReconstructDense(moved, images, options, {}, &first.depth_maps);
  EXPECT_TRUE(fourth.images[2].reused);
  EXPECT_LT((fourth.depth_maps[2].T_cam_world.translation() - t_cam_world[2]).norm(), 1e-12);
}

}  // namespace
}  // namespace mavis::recon
