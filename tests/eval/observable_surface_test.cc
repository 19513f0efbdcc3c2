#include "mavis/eval/observable_surface.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "mavis/base/errors.h"

namespace mavis::eval {
namespace {

// An axis-aligned box [lo, hi] with outward-facing triangles (or inward when flip).
TriangleMesh Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool flip = false) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                            i & 4 ? hi.z() : lo.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    if (flip) {
      m.triangles.emplace_back(q[0], q[2], q[1]);
      m.triangles.emplace_back(q[0], q[3], q[2]);
    } else {
      m.triangles.emplace_back(q[0], q[1], q[2]);
      m.triangles.emplace_back(q[0], q[2], q[3]);
    }
  }
  return m;
}

TriangleMesh Ground(double half_size) {
  TriangleMesh m;
  m.vertices = {{-half_size, -half_size, 0},
                {half_size, -half_size, 0},
                {half_size, half_size, 0},
                {-half_size, half_size, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TriangleMesh Merge(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m = a;
  const int base = static_cast<int>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (const Eigen::Vector3i& t : b.triangles)
    m.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  return m;
}

TEST(ObservableSurface, ABoxOnTheGroundHidesOnlyItsBottom) {
  for (bool flip : {false, true}) {
    const TriangleMesh box = Box({-1, -1, 0}, {1, 1, 2}, flip);
    const ObservableSurface s = ExtractObservableSurface(box, Merge(Ground(30), box));
    EXPECT_NEAR(s.target_area_m2, 24.0, 1e-9);
    // Sides and top: 20 m^2; the faces touching the bottom edges stay (their probes reach out).
    EXPECT_NEAR(s.observable_area_m2, 20.0, 0.3) << "flip " << flip;
  }
}

TEST(ObservableSurface, ALidHidesTheTopOfTheBoxUnderIt) {
  // Walls 4 x 4 x 2 with a 0.2 m slab lying on them that overhangs by 0.5 m: the walls' top is
  // enclosed, the slab's underside is seen only along its overhang.
  const TriangleMesh walls = Box({-2, -2, 0}, {2, 2, 2});
  const TriangleMesh lid = Box({-2.5, -2.5, 2}, {2.5, 2.5, 2.2});
  const TriangleMesh target = Merge(walls, lid);
  const ObservableSurface s = ExtractObservableSurface(target, Merge(Ground(30), target));
  const double walls_sides = 4 * 4 * 2;
  const double lid_top = 25, lid_sides = 4 * 5 * 0.2, overhang = 25 - 16;
  const double expected = walls_sides + lid_top + lid_sides + overhang;
  EXPECT_NEAR(s.target_area_m2, 16 * 2 + 4 * 4 * 2 + 50 + lid_sides, 1e-9);
  EXPECT_NEAR(s.observable_area_m2, expected, 0.06 * expected);
  EXPECT_LT(s.observable_area_m2, expected + 4.0);  // not the 16 m^2 wall top, nor the lid's
}

TEST(ObservableSurface, SplitLongEdgesKeepsAreaAndWinding) {
  const TriangleMesh box = Box({0, 0, 0}, {3, 1, 1});
  const TriangleMesh split = SplitLongEdges(box, 0.3);
  double area = 0.0;
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : split.triangles) {
    const Eigen::Vector3d& a = split.vertices[t[0]];
    const Eigen::Vector3d& b = split.vertices[t[1]];
    const Eigen::Vector3d& c = split.vertices[t[2]];
    for (int e = 0; e < 3; ++e) {
      EXPECT_LE((split.vertices[t[(e + 1) % 3]] - split.vertices[t[e]]).norm(), 0.3 + 1e-12);
    }
    const Eigen::Vector3d cr = (b - a).cross(c - a);
    area += 0.5 * cr.norm();
    // Outward: the normal points away from the box centre.
    EXPECT_GT(cr.dot((a + b + c) / 3.0 - Eigen::Vector3d(1.5, 0.5, 0.5)), 0.0);
    normal_sum += cr;
  }
  EXPECT_NEAR(area, 2 * (3 + 3 + 1), 1e-9);
  EXPECT_LT(normal_sum.norm(), 1e-9);  // a closed surface
}

TEST(ObservableSurface, BadInput) {
  EXPECT_THROW(ExtractObservableSurface(TriangleMesh{}, Ground(1)), std::logic_error);
  ObservableSurfaceOptions options;
  options.voxel_m = 0.0;
  EXPECT_THROW(ExtractObservableSurface(Box({0, 0, 0}, {1, 1, 1}), Ground(5), options),
               InvalidOptions);
}

}  // namespace
}  // namespace mavis::eval
