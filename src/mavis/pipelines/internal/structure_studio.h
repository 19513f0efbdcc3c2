#pragma once

// The simulated `structure` scene as the active-modeling runs use it: the renderer of its
// 640 x 368 colour views, its ground truth (the whole structure mesh and the part of it a camera
// could see at all, eval/observable_surface.h) and the evaluation of a reconstructed surface
// against both. Shared by the active loop (active_model.cc) and the hand-designed plans
// (capture_plan_model.cc) so that every model is judged the same way.

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "mavis/eval/model_accuracy.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/triangle_mesh.h"
#include "mavis/nbv/camera_view.h"

namespace mavis::sim {
class GlRenderer;
class CameraRenderer;
}  // namespace mavis::sim

namespace mavis::pipelines::internal {

struct ModelEvaluation {
  eval::ModelAccuracy accuracy;    // against the whole structure mesh
  eval::ModelAccuracy observable;  // completeness against its observable part
};

class StructureStudio {
 public:
  // Throws std::runtime_error starting "no OpenGL context" when rendering is impossible.
  StructureStudio(std::uint64_t scene_seed, double texel_scale, const nbv::CameraView& camera,
                  double tau_m);
  ~StructureStudio();
  StructureStudio(const StructureStudio&) = delete;
  StructureStudio& operator=(const StructureStudio&) = delete;

  cv::Mat Render(const SE3d& T_world_cam);  // BGR colour
  // Accuracy against the whole scene (ground included), cropped to the structure + 2 tau;
  // completeness against the structure and against its observable part.
  ModelEvaluation Evaluate(const TriangleMesh& surface) const;
  // Closest approach of a polyline (sampled every 0.1 m) to the true scene.
  double MinDistanceToScene(const std::vector<Eigen::Vector3d>& path_world) const;

  const TriangleMesh& ground_truth() const { return ground_truth_; }
  const TriangleMesh& observable_ground_truth() const { return observable_ground_truth_; }
  double observable_fraction() const { return observable_fraction_; }

 private:
  TriangleMesh ground_truth_;
  TriangleMesh observable_ground_truth_;
  double observable_fraction_ = 0.0;
  TriangleMesh scene_mesh_;
  double tau_m_;
  std::unique_ptr<sim::GlRenderer> renderer_;
  std::unique_ptr<sim::CameraRenderer> camera_renderer_;
};

}  // namespace mavis::pipelines::internal
