#include "mavis/pipelines/internal/structure_studio.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mavis/cameras/pinhole_camera.h"
#include "mavis/eval/observable_surface.h"
#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/scene_generators.h"

namespace mavis::pipelines::internal {
namespace {

TriangleMesh ToMesh(const sim::WorldMesh& w) {
  TriangleMesh mesh;
  mesh.vertices = w.vertices;
  mesh.triangles = w.triangles;
  return mesh;
}

}  // namespace

StructureStudio::StructureStudio(std::uint64_t scene_seed, double texel_scale,
                                 const nbv::CameraView& camera, double tau_m)
    : tau_m_(tau_m) {
  const sim::Scene scene = sim::MakeStructureScene(
      sim::SceneGeneratorOptions{.seed = scene_seed, .texel_scale = texel_scale});
  ground_truth_ = ToMesh(sim::StructureGroundTruth(scene));
  scene_mesh_ = ToMesh(sim::ExtractWorldMesh(scene, ""));
  eval::ObservableSurface observable = eval::ExtractObservableSurface(ground_truth_, scene_mesh_);
  observable_ground_truth_ = std::move(observable.mesh);
  observable_fraction_ = observable.observable_fraction();
  std::string error;
  renderer_ = sim::GlRenderer::Create(scene, {}, &error);
  if (!renderer_) throw std::runtime_error("no OpenGL context for rendering: " + error);
  auto pinhole = std::make_shared<PinholeCamera>(
      Eigen::Vector4d(camera.fx, camera.fy, camera.cx, camera.cy), camera.width, camera.height);
  camera_renderer_ = std::make_unique<sim::CameraRenderer>(renderer_.get(), pinhole);
}

StructureStudio::~StructureStudio() = default;

cv::Mat StructureStudio::Render(const SE3d& T_world_cam) {
  const sim::RenderOutputs outputs{.grey = false, .colour = true, .depth = false};
  return camera_renderer_->Render(T_world_cam, 0, outputs).colour;
}

ModelEvaluation StructureStudio::Evaluate(const TriangleMesh& surface) const {
  ModelEvaluation out;
  if (surface.triangles.empty()) return out;
  const eval::ModelAccuracyOptions options{
      .tau_m = tau_m_, .sample_spacing_m = 0.0, .crop_margin_m = 2.0 * tau_m_};
  out.accuracy = eval::EvaluateModelAccuracy(surface, ground_truth_, options, &scene_mesh_);
  out.observable =
      eval::EvaluateModelAccuracy(surface, observable_ground_truth_, options, &scene_mesh_);
  return out;
}

double StructureStudio::MinDistanceToScene(const std::vector<Eigen::Vector3d>& path) const {
  const eval::SurfaceDistance distance(scene_mesh_);
  double min_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Eigen::Vector3d a = path[i];
    const Eigen::Vector3d b = i + 1 < path.size() ? path[i + 1] : a;
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
    for (int s = 0; s <= steps; ++s) {
      min_distance = std::min(min_distance, distance.Distance(a + (b - a) * (double(s) / steps)));
    }
  }
  return min_distance;
}

}  // namespace mavis::pipelines::internal
