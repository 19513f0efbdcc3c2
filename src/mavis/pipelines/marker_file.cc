#include "mavis/pipelines/marker_file.h"

#include <cmath>
#include <set>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "mavis/base/errors.h"
#include "mavis/features/april_tag.h"
#include "mavis/pipelines/internal/section_reader.h"
#include "mavis/sim/scene_builder.h"

namespace mavis::pipelines {

std::vector<coslam::KnownMarker> LoadMarkerFile(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError(path, 0, "no such marker file");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, fmt::format("not valid YAML: {}", e.msg));
  }
  const internal::SectionReader r(path);
  if (!root.IsMap() || !root["markers"]) {
    throw InputError(path, 1, "expected a map with a 'markers' list");
  }
  r.CheckMap(root, "the marker file", {"markers"});
  const YAML::Node list = root["markers"];
  if (!list.IsSequence() || list.size() == 0) r.Fail(list, "'markers' must be a non-empty list");
  std::vector<coslam::KnownMarker> out;
  std::set<int> ids;
  for (const YAML::Node& m : list) {
    r.CheckMap(m, "a marker",
               {"id", "size_m", "position_world", "facing_world", "rotation_rpy_deg"});
    if (!m["id"] || !m["size_m"] || !m["position_world"]) {
      r.Fail(m, "a marker needs id, size_m and position_world");
    }
    coslam::KnownMarker k;
    k.id = r.Int(m, "id", -1);
    if (k.id < 0 || k.id > 586)
      r.Fail(m["id"], fmt::format("id {}: tag36h11 has ids 0..586", k.id));
    if (!ids.insert(k.id).second) r.Fail(m["id"], fmt::format("marker {} is listed twice", k.id));
    k.size_m = r.Positive(m, "size_m", 0.0);
    const Eigen::Vector3d position = r.Vector(m["position_world"], "position_world", 3);
    const bool facing = static_cast<bool>(m["facing_world"]);
    const bool rpy = static_cast<bool>(m["rotation_rpy_deg"]);
    if (facing == rpy) r.Fail(m, "a marker needs one of facing_world or rotation_rpy_deg");
    if (facing) {
      const Eigen::Vector3d f = r.Vector(m["facing_world"], "facing_world", 3);
      if (std::hypot(f.x(), f.y()) < 1e-6) {
        r.Fail(m["facing_world"], "facing_world must have a horizontal part");
      }
      k.T_world_marker = features::UprightMarkerPose(position, f);
    } else {
      const Eigen::Vector3d deg = r.Vector(m["rotation_rpy_deg"], "rotation_rpy_deg", 3);
      const Eigen::Vector3d a = deg * M_PI / 180.0;
      k.T_world_marker = sim::PoseFromRpy(position, a.x(), a.y(), a.z());
    }
    out.push_back(k);
  }
  return out;
}

}  // namespace mavis::pipelines
