#pragma once

// MeshRayCaster: first-hit and occlusion queries against one triangle mesh (the reconstructed
// model), on Embree 3. nbv cannot use the simulator's caster (estimators never see the world);
// this one knows nothing but the mesh it is given. Single-precision BVH, built on one thread so
// that results do not depend on the machine. Queries may run from several threads at once.

#include <memory>
#include <optional>

#include <Eigen/Core>

#include "mavis/geometry/triangle_mesh.h"

namespace mavis::nbv {

struct MeshHit {
  double distance_m = 0.0;  // along the unit ray direction
  int triangle_index = -1;
};

class MeshRayCaster {
 public:
  // The mesh must be consistent (TriangleMesh::IsConsistent); it is copied into the BVH.
  explicit MeshRayCaster(const TriangleMesh& mesh);
  ~MeshRayCaster();
  MeshRayCaster(const MeshRayCaster&) = delete;
  MeshRayCaster& operator=(const MeshRayCaster&) = delete;

  // The first triangle along origin + s * direction for s in (0, max_distance_m]; direction
  // need not be unit.
  std::optional<MeshHit> Cast(const Eigen::Vector3d& origin_world,
                              const Eigen::Vector3d& direction_world, double max_distance_m) const;
  // True when nothing lies on the segment a-b, ignoring `end_tolerance_m` at either end (so a
  // point on a surface is visible from outside it).
  bool Visible(const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world,
               double end_tolerance_m = 1e-3) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavis::nbv
