#include "mavis/pipelines/coslam_map_ply.h"

#include <sstream>

#include <fmt/format.h>

namespace mavis::pipelines {

std::string FormatCoSlamMapPly(std::span<const coslam::MapPointSummary> map,
                               std::span<const Eigen::Vector3d> dynamic_points) {
  std::ostringstream body;
  int n = 0;
  for (const coslam::MapPointSummary& p : map) {
    if (p.state == coslam::MapPointState::kFalse) continue;
    const char* rgb = "150 150 150";  // uncertain
    if (p.state == coslam::MapPointState::kStatic) rgb = "70 110 200";
    if (p.state == coslam::MapPointState::kDynamic) rgb = "230 40 40";
    body << fmt::format("{:.4f} {:.4f} {:.4f} {}\n", p.p_world.x(), p.p_world.y(), p.p_world.z(),
                        rgb);
    ++n;
  }
  for (const Eigen::Vector3d& p : dynamic_points) {
    body << fmt::format("{:.4f} {:.4f} {:.4f} 230 40 40\n", p.x(), p.y(), p.z());
    ++n;
  }
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\n"
      << "comment map frame; static points blue, uncertain grey, dynamic red\n"
      << "element vertex " << n
      << "\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
      << body.str();
  return out.str();
}

}  // namespace mavis::pipelines
