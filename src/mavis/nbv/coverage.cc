#include "mavis/nbv/coverage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/nbv/mesh_ray_caster.h"

namespace mavis::nbv {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

int ThreadCount(int requested, std::size_t work) {
  int n = requested > 0 ? requested : static_cast<int>(std::thread::hardware_concurrency());
  n = std::max(1, n);
  return static_cast<int>(std::min<std::size_t>(n, std::max<std::size_t>(1, work / 256)));
}

double SafeFraction(double part, double total) { return total > 0.0 ? part / total : 0.0; }

void AddToSummary(const FaceCoverage& face, double area, CoverageSummary* s) {
  ++s->num_faces;
  s->total_area_m2 += area;
  switch (face.state) {
    case FaceState::kReconstructed:
      s->reconstructed_area_m2 += area;
      break;
    case FaceState::kWeak:
      s->weak_area_m2 += area;
      break;
    case FaceState::kUnseen:
      s->unseen_area_m2 += area;
      break;
  }
  if (face.on_hole_border) s->hole_border_area_m2 += area;
}

}  // namespace

void CoverageOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(max_view_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_LE(max_view_angle_deg, 90.0);
  MAVIS_CHECK_OPTION_GE(min_distance_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_distance_m, min_distance_m);
  MAVIS_CHECK_OPTION_GE(ray_end_tolerance_m, 0.0);
  MAVIS_CHECK_OPTION_GE(min_views_reconstructed, 1);
  MAVIS_CHECK_OPTION_GE(min_triangulation_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_LT(min_triangulation_angle_deg, 180.0);
  MAVIS_CHECK_OPTION_GE(min_confidence, 0.0);
  MAVIS_CHECK_OPTION_LE(min_confidence, 1.0);
  MAVIS_CHECK_OPTION_GE(hole_border_rings, 0);
  MAVIS_CHECK_OPTION_GE(num_threads, 0);
}

const char* FaceStateName(FaceState state) {
  switch (state) {
    case FaceState::kUnseen:
      return "unseen";
    case FaceState::kWeak:
      return "weak";
    case FaceState::kReconstructed:
      return "reconstructed";
  }
  return "?";
}

double CoverageSummary::reconstructed_fraction() const {
  return SafeFraction(reconstructed_area_m2, total_area_m2);
}
double CoverageSummary::weak_fraction() const { return SafeFraction(weak_area_m2, total_area_m2); }
double CoverageSummary::unseen_fraction() const {
  return SafeFraction(unseen_area_m2, total_area_m2);
}

double MaxTriangulationAngleDeg(const Eigen::Vector3d& point,
                                const std::vector<Eigen::Vector3d>& centers) {
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(centers.size());
  for (const Eigen::Vector3d& c : centers) {
    const Eigen::Vector3d r = c - point;
    if (r.norm() > 0.0) rays.push_back(r.normalized());
  }
  double min_cos = 1.0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    for (std::size_t j = i + 1; j < rays.size(); ++j)
      min_cos = std::min(min_cos, rays[i].dot(rays[j]));
  }
  return std::acos(std::clamp(min_cos, -1.0, 1.0)) / kRadPerDeg;
}

CoverageResult EvaluateCoverage(const TriangleMesh& mesh, const std::vector<CameraView>& views,
                                const CoverageOptions& options,
                                const std::vector<double>& face_confidence) {
  options.Check();
  for (const CameraView& view : views) view.Check();
  if (!mesh.IsConsistent()) {
    throw InputError(
        "model mesh", 0,
        "inconsistent mesh: a face index or attribute array does not fit the vertices");
  }
  const std::size_t num_faces = mesh.triangles.size();
  if (!face_confidence.empty() && face_confidence.size() != num_faces) {
    throw InputError(
        "model mesh", 0,
        fmt::format("{} face confidences for {} faces", face_confidence.size(), num_faces));
  }
  const auto start = std::chrono::steady_clock::now();
  CoverageResult result;
  result.geometry = ComputeFaceGeometry(mesh);
  result.faces.resize(num_faces);
  result.face_views.resize(num_faces);
  result.summary.num_views = static_cast<int>(views.size());
  if (num_faces == 0) return result;

  const MeshRayCaster caster(mesh);
  const std::vector<bool> hole_border = MarkHoleBorderFaces(mesh, options.hole_border_rings);
  const double cos_max_angle = std::cos(options.max_view_angle_deg * kRadPerDeg);
  std::vector<Eigen::Vector3d> centers;
  for (const CameraView& view : views) centers.push_back(view.center_world());

  // Faces are split among threads by index; each writes only its own slots.
  auto evaluate_range = [&](std::size_t begin, std::size_t end) {
    std::vector<Eigen::Vector3d> seen_from;
    for (std::size_t f = begin; f < end; ++f) {
      FaceCoverage& face = result.faces[f];
      std::vector<int>& face_views = result.face_views[f];
      const Eigen::Vector3d& c = result.geometry.centroids[f];
      const Eigen::Vector3d& n = result.geometry.normals[f];
      seen_from.clear();
      double min_distance = 0.0;
      double best_cos = -1.0;
      if (result.geometry.areas_m2[f] > 0.0) {
        for (std::size_t v = 0; v < views.size(); ++v) {
          const Eigen::Vector3d to_camera = centers[v] - c;
          const double distance = to_camera.norm();
          if (distance < options.min_distance_m || distance > options.max_distance_m) continue;
          const double cos_angle = n.dot(to_camera) / distance;
          if (cos_angle < cos_max_angle) continue;
          if (!views[v].Project(c, -options.image_margin_px)) continue;
          if (!caster.Visible(centers[v], c, options.ray_end_tolerance_m)) continue;
          face_views.push_back(static_cast<int>(v));
          seen_from.push_back(centers[v]);
          if (min_distance == 0.0 || distance < min_distance) min_distance = distance;
          best_cos = std::max(best_cos, cos_angle);
        }
      }
      face.num_views = static_cast<int>(face_views.size());
      face.min_distance_m = min_distance;
      face.best_view_angle_deg =
          face.num_views > 0 ? std::acos(std::clamp(best_cos, -1.0, 1.0)) / kRadPerDeg : 180.0;
      face.max_triangulation_angle_deg = MaxTriangulationAngleDeg(c, seen_from);
      face.confidence = face_confidence.empty() ? 1.0 : face_confidence[f];
      face.on_hole_border = hole_border[f];
      if (face.num_views == 0 || face.on_hole_border) {
        face.state = FaceState::kUnseen;
      } else if (face.num_views >= options.min_views_reconstructed &&
                 face.max_triangulation_angle_deg >= options.min_triangulation_angle_deg &&
                 (face_confidence.empty() || face.confidence >= options.min_confidence)) {
        face.state = FaceState::kReconstructed;
      } else {
        face.state = FaceState::kWeak;
      }
    }
  };
  const int num_threads = ThreadCount(options.num_threads, num_faces);
  if (num_threads == 1) {
    evaluate_range(0, num_faces);
  } else {
    std::vector<std::thread> threads;
    const std::size_t chunk = (num_faces + num_threads - 1) / num_threads;
    for (int t = 0; t < num_threads; ++t) {
      const std::size_t begin = t * chunk;
      const std::size_t end = std::min(num_faces, begin + chunk);
      if (begin < end) threads.emplace_back(evaluate_range, begin, end);
    }
    for (std::thread& thread : threads) thread.join();
  }
  for (std::size_t f = 0; f < num_faces; ++f) {
    AddToSummary(result.faces[f], result.geometry.areas_m2[f], &result.summary);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

CoverageSummary SummarizeInBox(const CoverageResult& coverage, const Eigen::Vector3d& box_min,
                               const Eigen::Vector3d& box_max) {
  CoverageSummary s;
  s.num_views = coverage.summary.num_views;
  for (std::size_t f = 0; f < coverage.faces.size(); ++f) {
    const Eigen::Vector3d& c = coverage.geometry.centroids[f];
    if ((c.array() < box_min.array()).any() || (c.array() > box_max.array()).any()) continue;
    AddToSummary(coverage.faces[f], coverage.geometry.areas_m2[f], &s);
  }
  return s;
}

}  // namespace mavis::nbv
