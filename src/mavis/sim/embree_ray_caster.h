#pragma once

// EmbreeRayCaster: the RayCaster of the simulator, on Embree 3 (single-precision BVHs). Static
// meshes are baked into the world once; each mesh marked `moving` is a child scene placed by an
// instance transform, so moving it (SetMeshPose / UpdateMovingMeshes) costs one top-level
// rebuild of a handful of objects, not a rebuild of its triangles.
//
// Hits report the distance along the unit ray direction, the world point, the geometric normal
// of the hit triangle (unit, facing the ray origin) and the mesh and triangle indices of the
// Scene. Not copyable; Cast and Visible may be called from several threads at once, but not
// while a pose is being updated.

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/sim/ray_caster.h"
#include "mavis/sim/scene.h"

namespace mavis::sim {

class EmbreeRayCaster final : public RayCaster {
 public:
  explicit EmbreeRayCaster(const Scene& scene);
  ~EmbreeRayCaster() override;
  EmbreeRayCaster(const EmbreeRayCaster&) = delete;
  EmbreeRayCaster& operator=(const EmbreeRayCaster&) = delete;

  std::optional<RayHit> Cast(const Eigen::Vector3d& origin_world,
                             const Eigen::Vector3d& direction_world,
                             double max_distance_m) const override;
  // Ignores hits within 0.1 mm of either end, so that points on surfaces can see each other.
  bool Visible(const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world) const override;

  // Moves a mesh that was marked `moving` in the scene given to the constructor.
  void SetMeshPose(int mesh_index, const SE3d& T_world_mesh);
  // Takes T_world_mesh of every moving mesh of `scene` (the same scene, poses changed).
  void UpdateMovingMeshes(const Scene& scene);

  // z-depth (metres along the optical axis) of every pixel of `camera` at T_world_cam, by one
  // ray per pixel; 0 where nothing is hit within max_distance_m or the pixel has no ray.
  cv::Mat CastDepthImage(const CameraModel& camera, const SE3d& T_world_cam,
                         double max_distance_m = 1000.0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavis::sim
