#pragma once

// Accuracy and completeness of a reconstructed surface against a ground-truth mesh, as the
// thesis' Tables 6.2/6.3 (and the Middlebury/DTU evaluations) report them:
//   accuracy      distances from points sampled on the model to the ground-truth surface
//                 (mean, RMS, median, 90th percentile);
//   completeness  the fraction of points sampled on the ground-truth surface that lie within
//                 tau (and 2 tau) of the model.
// Both meshes are sampled uniformly by area with the same spacing; a model without faces is
// taken as a point cloud (its vertices are the samples and the targets). Distances are exact
// point-to-triangle distances through a bounding-volume hierarchy.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/triangle_mesh.h"

namespace mavis::eval {

struct ModelAccuracyOptions {
  double tau_m = 0.01;            // completeness threshold (and 2 tau)
  double sample_spacing_m = 0.0;  // surface sample spacing; 0: tau / 2
  // Model samples outside the ground truth's bounding box grown by this margin do not count
  // for accuracy (ground and background the ground truth does not model); < 0: no crop.
  double crop_margin_m = -1.0;
  std::int64_t max_samples = 4'000'000;  // per mesh; the spacing grows to stay below
  std::uint64_t seed = 1;
  void Check() const;
};

struct ModelAccuracy {
  double tau_m = 0.0;
  double sample_spacing_m = 0.0;
  // Accuracy: model -> ground truth, metres.
  double mean_m = 0.0;
  double rms_m = 0.0;
  double median_m = 0.0;
  double p90_m = 0.0;
  double model_within_tau = 0.0;  // fraction of model samples within tau of the ground truth
  // Completeness: ground truth -> model, fractions in [0, 1].
  double completeness_tau = 0.0;
  double completeness_2tau = 0.0;
  double completeness_mean_m = 0.0;    // mean ground truth -> model distance
  std::int64_t num_model_samples = 0;  // after cropping
  std::int64_t num_cropped_samples = 0;
  std::int64_t num_gt_samples = 0;
};

// Throws InvalidOptions for bad options; a ground truth without faces, an empty model or an
// accuracy reference without faces is a
// MAVIS_CHECK failure (the CLI checks the files first). accuracy_reference: when given, accuracy
// distances go to this mesh instead (the whole scene, so that the ground and other objects
// around the structure are judged against what they are); completeness and the crop box still
// use ground_truth.
ModelAccuracy EvaluateModelAccuracy(const TriangleMesh& model, const TriangleMesh& ground_truth,
                                    const ModelAccuracyOptions& options,
                                    const TriangleMesh* accuracy_reference = nullptr);

// Points sampled uniformly by area, about one per spacing^2 (deterministic for a seed).
std::vector<Eigen::Vector3d> SampleSurface(const TriangleMesh& mesh, double spacing_m,
                                           std::uint64_t seed);

// Distances from points to the nearest triangle (or point, for a mesh without faces).
class SurfaceDistance {
 public:
  explicit SurfaceDistance(const TriangleMesh& mesh);
  ~SurfaceDistance();
  SurfaceDistance(const SurfaceDistance&) = delete;
  SurfaceDistance& operator=(const SurfaceDistance&) = delete;
  double Distance(const Eigen::Vector3d& p) const;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace mavis::eval
