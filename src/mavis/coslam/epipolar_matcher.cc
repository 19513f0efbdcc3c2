#include "mavis/coslam/epipolar_matcher.h"

#include <cmath>
#include <limits>

#include "mavis/base/errors.h"
#include "mavis/features/matcher.h"
#include "mavis/geometry/so3.h"

namespace mavis::coslam {

void EpipolarMatchOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(band_px, 0.0);
  MAVIS_CHECK_OPTION_GE(max_distance, 0);
  MAVIS_CHECK_OPTION_GT(max_ratio, 0.0);
}

std::vector<EpipolarMatch> MatchAlongEpipolarLines(const EpipolarMatchSide& a,
                                                   const EpipolarMatchSide& b,
                                                   const EpipolarMatchOptions& options) {
  options.Check();
  MAVIS_CHECK(a.descriptors.rows == static_cast<int>(a.xn.size()) &&
                  b.descriptors.rows == static_cast<int>(b.xn.size()),
              "descriptor rows do not match the features");
  std::vector<EpipolarMatch> out;
  if (a.xn.empty() || b.xn.empty()) return out;
  const SE3d T_b_a = b.T_world_cam.inverse() * a.T_world_cam;
  if (T_b_a.translation().norm() < 1e-9) return out;
  // x_b^T E x_a = 0; E^T maps b's rays to lines in a.
  const Eigen::Matrix3d E = SO3d::Hat(T_b_a.translation()) * T_b_a.rotation().matrix();

  const int na = static_cast<int>(a.xn.size());
  const int nb = static_cast<int>(b.xn.size());
  std::vector<Eigen::Vector3d> lines_in_b(na), lines_in_a(nb);
  for (int i = 0; i < na; ++i) {
    Eigen::Vector3d l = E * a.xn[i].homogeneous();
    const double norm = l.head<2>().norm();
    lines_in_b[i] = norm > 1e-12 ? Eigen::Vector3d(l / norm) : Eigen::Vector3d::Zero();
  }
  for (int j = 0; j < nb; ++j) {
    Eigen::Vector3d l = E.transpose() * b.xn[j].homogeneous();
    const double norm = l.head<2>().norm();
    lines_in_a[j] = norm > 1e-12 ? Eigen::Vector3d(l / norm) : Eigen::Vector3d::Zero();
  }
  const double band_b = options.band_px / b.focal_px;
  const double band_a = options.band_px / a.focal_px;

  struct Best {
    int index = -1;
    int distance = std::numeric_limits<int>::max();
    int second = std::numeric_limits<int>::max();
    double epipolar = 0.0;
  };
  std::vector<Best> best_of_a(na), best_of_b(nb);
  for (int i = 0; i < na; ++i) {
    if (lines_in_b[i].isZero()) continue;
    for (int j = 0; j < nb; ++j) {
      if (lines_in_a[j].isZero()) continue;
      const double d_b = std::abs(lines_in_b[i].dot(b.xn[j].homogeneous()));
      if (d_b > band_b) continue;
      if (std::abs(lines_in_a[j].dot(a.xn[i].homogeneous())) > band_a) continue;
      const int h = features::HammingDistance(a.descriptors, i, b.descriptors, j);
      Best& ba = best_of_a[i];
      if (h < ba.distance) {
        ba.second = ba.distance;
        ba.distance = h;
        ba.index = j;
        ba.epipolar = d_b * b.focal_px;
      } else if (h < ba.second) {
        ba.second = h;
      }
      Best& bb = best_of_b[j];
      if (h < bb.distance) {
        bb.second = bb.distance;
        bb.distance = h;
        bb.index = i;
      } else if (h < bb.second) {
        bb.second = h;
      }
    }
  }
  for (int i = 0; i < na; ++i) {
    const Best& ba = best_of_a[i];
    if (ba.index < 0 || ba.distance > options.max_distance) continue;
    if (ba.second != std::numeric_limits<int>::max() &&
        !(ba.distance < options.max_ratio * ba.second)) {
      continue;
    }
    if (best_of_b[ba.index].index != i) continue;  // not mutual
    out.push_back({i, ba.index, ba.distance, ba.epipolar});
  }
  return out;
}

}  // namespace mavis::coslam
