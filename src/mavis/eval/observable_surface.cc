#include "mavis/eval/observable_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <vector>

#include <Eigen/Geometry>

#include "mavis/base/errors.h"

namespace mavis::eval {
namespace {

enum Cell : std::uint8_t { kFree = 0, kSolid = 1, kExterior = 2 };

class VoxelGrid {
 public:
  VoxelGrid(const Eigen::AlignedBox3d& box, double voxel_m) : origin_(box.min()), h_(voxel_m) {
    const Eigen::Vector3d extent = box.sizes() / voxel_m;
    nx_ = std::max(1, static_cast<int>(std::ceil(extent.x())));
    ny_ = std::max(1, static_cast<int>(std::ceil(extent.y())));
    nz_ = std::max(1, static_cast<int>(std::ceil(extent.z())));
    cells_.assign(static_cast<std::size_t>(nx_) * ny_ * nz_, kFree);
    box_ = Eigen::AlignedBox3d(origin_, origin_ + h_ * Eigen::Vector3d(nx_, ny_, nz_));
  }

  const Eigen::AlignedBox3d& box() const { return box_; }

  // -1 outside the grid.
  std::int64_t Index(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = (p - origin_) / h_;
    const int x = static_cast<int>(std::floor(q.x()));
    const int y = static_cast<int>(std::floor(q.y()));
    const int z = static_cast<int>(std::floor(q.z()));
    if (x < 0 || y < 0 || z < 0 || x >= nx_ || y >= ny_ || z >= nz_) return -1;
    return Flat(x, y, z);
  }

  // Marks the voxels a triangle passes through by sampling it densely (a third of a voxel), after
  // splitting parts that reach beyond the grid so that a 60 m ground quad costs only its
  // overlap.
  void Rasterise(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    Eigen::AlignedBox3d tri(a);
    tri.extend(b);
    tri.extend(c);
    if (!tri.intersects(box_)) return;
    const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
    const double longest = std::max({ab, bc, ca});
    if (longest > 1.0 && !box_.contains(tri)) {
      if (ab >= bc && ab >= ca) {
        const Eigen::Vector3d m = 0.5 * (a + b);
        Rasterise(a, m, c);
        Rasterise(m, b, c);
      } else if (bc >= ca) {
        const Eigen::Vector3d m = 0.5 * (b + c);
        Rasterise(a, b, m);
        Rasterise(a, m, c);
      } else {
        const Eigen::Vector3d m = 0.5 * (c + a);
        Rasterise(a, b, m);
        Rasterise(m, b, c);
      }
      return;
    }
    const int n = std::max(1, static_cast<int>(std::ceil(longest / (h_ / 3.0))));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        const std::int64_t k = Index(p);
        if (k >= 0) cells_[k] = kSolid;
      }
    }
  }

  void GrowSolid() {
    std::vector<std::uint8_t> grown = cells_;
    for (int z = 0; z < nz_; ++z) {
      for (int y = 0; y < ny_; ++y) {
        for (int x = 0; x < nx_; ++x) {
          if (cells_[Flat(x, y, z)] != kSolid) continue;
          ForNeighbours(x, y, z, [&](std::int64_t k) { grown[k] = kSolid; });
        }
      }
    }
    cells_.swap(grown);
  }

  // Flood fill of the free space from the top layer of the grid.
  void MarkExteriorFromSky() {
    std::deque<std::int64_t> queue;
    for (int y = 0; y < ny_; ++y) {
      for (int x = 0; x < nx_; ++x) {
        const std::int64_t k = Flat(x, y, nz_ - 1);
        if (cells_[k] == kFree) {
          cells_[k] = kExterior;
          queue.push_back(k);
        }
      }
    }
    while (!queue.empty()) {
      const std::int64_t k = queue.front();
      queue.pop_front();
      const int x = static_cast<int>(k % nx_);
      const int y = static_cast<int>((k / nx_) % ny_);
      const int z = static_cast<int>(k / (static_cast<std::int64_t>(nx_) * ny_));
      ForNeighbours(x, y, z, [&](std::int64_t m) {
        if (cells_[m] == kFree) {
          cells_[m] = kExterior;
          queue.push_back(m);
        }
      });
    }
  }

  bool IsExterior(const Eigen::Vector3d& p) const {
    const std::int64_t k = Index(p);
    return k >= 0 && cells_[k] == kExterior;
  }

  // The segment from start + skip * u to start + length * u crosses no solid voxel (checked every
  // half voxel) and ends in the exterior.
  bool ClearToExterior(const Eigen::Vector3d& start, const Eigen::Vector3d& u, double skip,
                       double length) const {
    for (double d = skip; d < length; d += 0.5 * h_) {
      const std::int64_t k = Index(start + d * u);
      if (k < 0 || cells_[k] == kSolid) return false;
    }
    return IsExterior(start + length * u);
  }

  double voxel() const { return h_; }

 private:
  std::int64_t Flat(int x, int y, int z) const {
    return (static_cast<std::int64_t>(z) * ny_ + y) * nx_ + x;
  }

  template <typename F>
  void ForNeighbours(int x, int y, int z, F&& f) const {
    if (x > 0) f(Flat(x - 1, y, z));
    if (x + 1 < nx_) f(Flat(x + 1, y, z));
    if (y > 0) f(Flat(x, y - 1, z));
    if (y + 1 < ny_) f(Flat(x, y + 1, z));
    if (z > 0) f(Flat(x, y, z - 1));
    if (z + 1 < nz_) f(Flat(x, y, z + 1));
  }

  Eigen::Vector3d origin_;
  double h_;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  Eigen::AlignedBox3d box_;
  std::vector<std::uint8_t> cells_;
};

double Area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

}  // namespace

void ObservableSurfaceOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(voxel_m, 0.0);
  MAVIS_CHECK_OPTION_GT(margin_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_edge_m, 0.0);
  MAVIS_CHECK_OPTION_GT(probe_distance_m, 0.0);
  MAVIS_CHECK_OPTION_LT(probe_distance_m, margin_m);
}

TriangleMesh SplitLongEdges(const TriangleMesh& mesh, double max_edge_m) {
  MAVIS_CHECK(max_edge_m > 0.0);
  TriangleMesh out;
  std::vector<std::array<Eigen::Vector3d, 3>> stack;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    stack.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
    while (!stack.empty()) {
      const std::array<Eigen::Vector3d, 3> tri = stack.back();
      stack.pop_back();
      int longest = 0;
      double longest_len = 0.0;
      for (int e = 0; e < 3; ++e) {
        const double len = (tri[(e + 1) % 3] - tri[e]).norm();
        if (len > longest_len) {
          longest_len = len;
          longest = e;
        }
      }
      if (longest_len <= max_edge_m) {
        const int base = static_cast<int>(out.vertices.size());
        out.vertices.insert(out.vertices.end(), tri.begin(), tri.end());
        out.triangles.emplace_back(base, base + 1, base + 2);
        continue;
      }
      // Bisect edge (longest, longest + 1); both halves keep the winding.
      const int i0 = longest, i1 = (longest + 1) % 3, i2 = (longest + 2) % 3;
      const Eigen::Vector3d m = 0.5 * (tri[i0] + tri[i1]);
      stack.push_back({tri[i0], m, tri[i2]});
      stack.push_back({m, tri[i1], tri[i2]});
    }
  }
  return out;
}

ObservableSurface ExtractObservableSurface(const TriangleMesh& target, const TriangleMesh& scene,
                                           const ObservableSurfaceOptions& options) {
  options.Check();
  MAVIS_CHECK(!target.triangles.empty(), "the target surface needs faces");
  const TriangleMesh split = SplitLongEdges(target, options.max_edge_m);
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : split.vertices) box.extend(v);
  box.min().array() -= options.margin_m;
  box.max().array() += options.margin_m;
  VoxelGrid grid(box, options.voxel_m);
  for (const TriangleMesh* mesh : {&scene, &split}) {
    for (const Eigen::Vector3i& t : mesh->triangles) {
      grid.Rasterise(mesh->vertices[t[0]], mesh->vertices[t[1]], mesh->vertices[t[2]]);
    }
  }
  grid.GrowSolid();
  grid.MarkExteriorFromSky();

  ObservableSurface out;
  const double s45 = std::sqrt(0.5);
  for (const Eigen::Vector3i& t : split.triangles) {
    const Eigen::Vector3d& a = split.vertices[t[0]];
    const Eigen::Vector3d& b = split.vertices[t[1]];
    const Eigen::Vector3d& c = split.vertices[t[2]];
    const double area = Area(a, b, c);
    out.target_area_m2 += area;
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    if (cross.norm() <= 0.0) continue;
    const Eigen::Vector3d n = cross.normalized();
    const Eigen::Vector3d t1 = (b - a).normalized();
    const Eigen::Vector3d t2 = n.cross(t1);
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    bool observable = false;
    for (double side : {1.0, -1.0}) {
      const Eigen::Vector3d ns = side * n;
      const std::array<Eigen::Vector3d, 5> directions = {ns, s45 * (ns + t1), s45 * (ns - t1),
                                                         s45 * (ns + t2), s45 * (ns - t2)};
      for (const Eigen::Vector3d& u : directions) {
        // The first 2.5 voxels are the face's own grown surface.
        if (grid.ClearToExterior(centroid, u, 2.5 * grid.voxel(), options.probe_distance_m)) {
          observable = true;
          break;
        }
      }
      if (observable) break;
    }
    if (!observable) continue;
    out.observable_area_m2 += area;
    const int base = static_cast<int>(out.mesh.vertices.size());
    out.mesh.vertices.insert(out.mesh.vertices.end(), {a, b, c});
    out.mesh.triangles.emplace_back(base, base + 1, base + 2);
  }
  return out;
}

}  // namespace mavis::eval
