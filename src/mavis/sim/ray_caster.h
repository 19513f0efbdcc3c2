#pragma once

// RayCaster: the ray queries the simulator needs beyond camera images (sonar range, visibility
// for coverage and next-best-view, exact depth checks). Implemented with Embree.

#include <optional>

#include <Eigen/Core>

namespace mavis::sim {

struct RayHit {
  double distance_m = 0.0;       // along the unit direction
  Eigen::Vector3d point_world;   // hit point
  Eigen::Vector3d normal_world;  // unit geometric normal, facing the ray origin
  int mesh_index = -1;           // into Scene::meshes
  int triangle_index = -1;
};

class RayCaster {
 public:
  virtual ~RayCaster() = default;
  // The first hit along origin + s * direction for s in (0, max_distance_m]; direction need not
  // be unit. nullopt when nothing is hit.
  virtual std::optional<RayHit> Cast(const Eigen::Vector3d& origin_world,
                                     const Eigen::Vector3d& direction_world,
                                     double max_distance_m) const = 0;
  // True when the segment a-b is free of geometry (used for visibility and shadow tests).
  virtual bool Visible(const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world) const = 0;
};

}  // namespace mavis::sim
