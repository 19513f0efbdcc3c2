#pragma once

// PointCloud and its colour type: the data of a PLY vertex element, shared by recon (dense
// points), sim (scene samples) and the map writers. Plain data; positions in metres in whatever
// frame the producer states (usually world).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mavis {

using Rgb8 = Eigen::Matrix<std::uint8_t, 3, 1>;  // red, green, blue, 0..255

// A named per-point scalar ("confidence", "intensity", "alpha"): any vertex property of a PLY
// file that is not a position, normal or colour.
struct PointField {
  std::string name;
  std::vector<float> values;  // one per point
};

struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  // empty, or one per point
  std::vector<Rgb8> colors;              // empty, or one per point
  std::vector<PointField> fields;        // each with one value per point

  std::size_t size() const { return points.size(); }
  // True when every optional array is empty or as long as `points`.
  bool IsConsistent() const;
  const PointField* field(const std::string& name) const;  // nullptr when absent
};

}  // namespace mavis
