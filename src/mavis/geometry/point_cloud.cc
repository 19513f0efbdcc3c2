#include "mavis/geometry/point_cloud.h"

namespace mavis {

bool PointCloud::IsConsistent() const {
  const std::size_t n = points.size();
  if (!normals.empty() && normals.size() != n) return false;
  if (!colors.empty() && colors.size() != n) return false;
  for (const PointField& f : fields) {
    if (f.values.size() != n || f.name.empty()) return false;
  }
  return true;
}

const PointField* PointCloud::field(const std::string& name) const {
  for (const PointField& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace mavis
