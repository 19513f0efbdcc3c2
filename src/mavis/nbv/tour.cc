#include "mavis/nbv/tour.h"

#include <algorithm>
#include <limits>

namespace mavis::nbv {
namespace {

double Euclidean(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm(); }

}  // namespace

std::vector<int> OrderTour(const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& points,
                           const TravelCost& cost) {
  const TravelCost d = cost ? cost : TravelCost(Euclidean);
  const int n = static_cast<int>(points.size());
  // Node 0 is the start, node i + 1 is points[i]; the cost matrix is computed once because a
  // safe travel cost walks the height map.
  std::vector<double> m(static_cast<std::size_t>(n + 1) * (n + 1), 0.0);
  auto node = [&](int i) -> const Eigen::Vector3d& { return i == 0 ? start : points[i - 1]; };
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      if (i != j) m[static_cast<std::size_t>(i) * (n + 1) + j] = d(node(i), node(j));
    }
  }
  auto c = [&](int i, int j) { return m[static_cast<std::size_t>(i) * (n + 1) + j]; };

  std::vector<int> path = {0};
  std::vector<bool> used(n + 1, false);
  used[0] = true;
  for (int step = 0; step < n; ++step) {
    int best = -1;
    for (int j = 1; j <= n; ++j) {
      if (!used[j] && (best < 0 || c(path.back(), j) < c(path.back(), best))) best = j;
    }
    used[best] = true;
    path.push_back(best);
  }
  // 2-opt on the open path with a fixed first node: reversing path[i..k] replaces edges
  // (i-1, i) and (k, k+1) (none after the last node) by (i-1, k) and (i, k+1). Costs may be
  // asymmetric in principle, so the reversed inner part is costed in full.
  auto segment_cost = [&](const std::vector<int>& p, int from, int to) {
    double s = 0.0;
    for (int i = from; i < to; ++i) s += c(p[i], p[i + 1]);
    return s;
  };
  auto path_cost = [&](const std::vector<int>& p) { return segment_cost(p, 0, n); };
  bool improved = true;
  while (improved) {
    improved = false;
    for (int i = 1; i < n; ++i) {
      for (int k = i + 1; k <= n; ++k) {
        const double before = c(path[i - 1], path[i]) + segment_cost(path, i, k) +
                              (k < n ? c(path[k], path[k + 1]) : 0.0);
        std::vector<int> candidate = path;
        std::reverse(candidate.begin() + i, candidate.begin() + k + 1);
        const double after = c(candidate[i - 1], candidate[i]) + segment_cost(candidate, i, k) +
                             (k < n ? c(candidate[k], candidate[k + 1]) : 0.0);
        if (after < before - 1e-9) {
          path.swap(candidate);
          improved = true;
        }
      }
    }
    // Or-opt: moving one view elsewhere in the order escapes some 2-opt local minima (an open
    // path has no wrap-around edge for 2-opt to use).
    for (int i = 1; i <= n && !improved; ++i) {
      const double before = path_cost(path);
      for (int j = 1; j <= n; ++j) {
        if (j == i) continue;
        std::vector<int> candidate = path;
        const int moved = candidate[i];
        candidate.erase(candidate.begin() + i);
        candidate.insert(candidate.begin() + j, moved);
        if (path_cost(candidate) < before - 1e-9) {
          path.swap(candidate);
          improved = true;
          break;
        }
      }
    }
  }
  std::vector<int> order;
  for (int i = 1; i <= n; ++i) order.push_back(path[i] - 1);
  return order;
}

double TourLength(const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& points,
                  const std::vector<int>& order, const TravelCost& cost) {
  const TravelCost d = cost ? cost : TravelCost(Euclidean);
  double length = 0.0;
  Eigen::Vector3d at = start;
  for (const int i : order) {
    length += d(at, points[i]);
    at = points[i];
  }
  return length;
}

std::vector<Eigen::Vector3d> SafeConnection(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                            const HeightMap& height_map,
                                            const SafeTravelOptions& options) {
  if (height_map.SegmentClear(a, b, options.radius_m, options.clearance_m)) return {b};
  const double z = std::max({options.cruise_z_m, a.z(), b.z()});
  std::vector<Eigen::Vector3d> path;
  if (a.z() < z) path.emplace_back(a.x(), a.y(), z);
  if ((b.head<2>() - a.head<2>()).norm() > 0.0) path.emplace_back(b.x(), b.y(), z);
  path.push_back(b);
  return path;
}

double SafeTravelLength(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const HeightMap& height_map, const SafeTravelOptions& options) {
  std::vector<Eigen::Vector3d> path = {a};
  const std::vector<Eigen::Vector3d> rest = SafeConnection(a, b, height_map, options);
  path.insert(path.end(), rest.begin(), rest.end());
  return PathLength(path);
}

double PathLength(const std::vector<Eigen::Vector3d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

}  // namespace mavis::nbv
