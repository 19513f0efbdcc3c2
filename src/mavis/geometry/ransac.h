#pragma once

// Ransac: a generic robust estimator (MSAC scoring, adaptive iteration count, optional local
// optimisation on the inlier set) shared by the two-view, homography and PnP solvers.
//
// An Estimator supplies:
//   using Model = ...;
//   static constexpr int kMinSamples = ...;
//   int NumData() const;
//   // Fills *models with the 0..k models of a minimal sample (indices into the data).
//   void EstimateMinimal(std::span<const int> sample, std::vector<Model>* models) const;
//   // Squared residual of datum i under the model, in the units of RansacOptions::threshold^2.
//   double SquaredResidual(const Model& model, int i) const;
//   // Non-minimal fit on an inlier set (local optimisation and the final polish); returns
//   // false when it cannot improve the model, which then stays as it was.
//   bool Refine(std::span<const int> inliers, Model* model) const;
//
// Deterministic: samples come from a base::Rng seeded by RansacOptions::seed. Data with a NaN
// residual are never inliers. After the loop the consensus set is refitted (Refine) while that
// lowers the MSAC cost, whether or not local optimisation ran inside the loop; the returned
// inlier mask is that of the returned model. The template body is in ransac_impl.h.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mavis {

struct RansacOptions {
  double threshold = 1.0;     // inlier bound on the residual (not squared)
  double confidence = 0.999;  // of drawing one all-inlier sample, for the adaptive stop
  int min_iterations = 10;
  int max_iterations = 1000;
  bool local_optimization = true;  // refit on the inliers whenever the best score improves
  std::uint64_t seed = 1;

  void Check() const;  // throws InvalidOptions naming the field
};

template <typename Model>
struct RansacResult {
  bool success = false;
  std::string message;  // why not, when !success
  Model model{};
  std::vector<char> inlier_mask;  // one per datum
  int num_inliers = 0;
  int num_iterations = 0;
  double inlier_ratio() const {
    return inlier_mask.empty() ? 0.0 : static_cast<double>(num_inliers) / inlier_mask.size();
  }
};

// Iterations needed so that an all-inlier sample of `sample_size` is drawn with `confidence`
// when a fraction `inlier_ratio` of the data are inliers.
int RansacIterationsNeeded(double inlier_ratio, int sample_size, double confidence);

template <typename Estimator>
RansacResult<typename Estimator::Model> Ransac(const Estimator& estimator,
                                               const RansacOptions& options);

}  // namespace mavis

#include "mavis/geometry/ransac_impl.h"  // IWYU pragma: export
