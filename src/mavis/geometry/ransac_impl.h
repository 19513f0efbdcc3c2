#pragma once

// The template body of Ransac (ransac.h). Kept apart so that the header reads as the interface.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include <fmt/format.h>

#include "mavis/base/rng.h"
#include "mavis/geometry/ransac.h"

namespace mavis {
namespace internal {

// MSAC cost of a model: inliers cost their squared residual, outliers the squared threshold.
// Stops once the cost reaches `bound` (the caller only wants a better model); then the returned
// cost is >= bound and *num_inliers is a partial count.
template <typename Estimator>
double MsacCost(const Estimator& estimator, const typename Estimator::Model& model, int n,
                double threshold2, double bound, int* num_inliers) {
  double cost = 0.0;
  int count = 0;
  for (int i = 0; i < n && cost < bound; ++i) {
    const double e2 = estimator.SquaredResidual(model, i);
    if (e2 <= threshold2) {  // NaN is not an inlier
      cost += e2;
      ++count;
    } else {
      cost += threshold2;
    }
  }
  *num_inliers = count;
  return cost;
}

template <typename Estimator>
void CollectInliers(const Estimator& estimator, const typename Estimator::Model& model, int n,
                    double threshold2, std::vector<int>* inliers) {
  inliers->clear();
  for (int i = 0; i < n; ++i) {
    if (estimator.SquaredResidual(model, i) <= threshold2) inliers->push_back(i);
  }
}

// Refits on the inliers of *model while that lowers the MSAC cost (at most `rounds` times).
template <typename Estimator>
void RefineOnInliers(const Estimator& estimator, int n, double threshold2, int rounds,
                     typename Estimator::Model* model, double* cost, int* num_inliers) {
  std::vector<int> inliers;
  for (int round = 0; round < rounds; ++round) {
    CollectInliers(estimator, *model, n, threshold2, &inliers);
    if (static_cast<int>(inliers.size()) < Estimator::kMinSamples) return;
    typename Estimator::Model candidate = *model;
    if (!estimator.Refine(std::span<const int>(inliers), &candidate)) return;
    int count = 0;
    const double candidate_cost = MsacCost(estimator, candidate, n, threshold2,
                                           std::numeric_limits<double>::infinity(), &count);
    if (!(candidate_cost < *cost)) return;
    const bool converged = candidate_cost > *cost * (1.0 - 1e-9) && count == *num_inliers;
    *model = candidate;
    *cost = candidate_cost;
    *num_inliers = count;
    if (converged) return;
  }
}

}  // namespace internal

template <typename Estimator>
RansacResult<typename Estimator::Model> Ransac(const Estimator& estimator,
                                               const RansacOptions& options) {
  using Model = typename Estimator::Model;
  constexpr int k = Estimator::kMinSamples;
  static_assert(k >= 1);
  options.Check();
  RansacResult<Model> result;
  const int n = estimator.NumData();
  result.inlier_mask.assign(static_cast<size_t>(std::max(n, 0)), 0);
  if (n < k) {
    result.message = fmt::format("{} data, need at least {}", n, k);
    return result;
  }
  const double threshold2 = options.threshold * options.threshold;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr int kLocalRounds = 4;

  Rng rng(options.seed);
  std::array<int, k> sample{};
  std::vector<Model> models;
  Model best{};
  double best_cost = kInf;
  int best_inliers = 0;
  int needed = options.max_iterations;
  int iteration = 0;
  for (; iteration < std::max(options.min_iterations, std::min(needed, options.max_iterations));
       ++iteration) {
    for (int s = 0; s < k; ++s) {
      bool fresh = false;
      while (!fresh) {
        sample[s] = static_cast<int>(rng.UniformInt(0, n - 1));
        fresh = std::find(sample.begin(), sample.begin() + s, sample[s]) == sample.begin() + s;
      }
    }
    models.clear();
    estimator.EstimateMinimal(std::span<const int>(sample), &models);
    bool improved = false;
    for (const Model& model : models) {
      int count = 0;
      const double cost = internal::MsacCost(estimator, model, n, threshold2, best_cost, &count);
      if (!(cost < best_cost)) continue;
      best = model;
      best_cost = cost;
      best_inliers = count;
      improved = true;
    }
    if (!improved) continue;
    if (options.local_optimization) {
      internal::RefineOnInliers(estimator, n, threshold2, kLocalRounds, &best, &best_cost,
                                &best_inliers);
    }
    needed = RansacIterationsNeeded(static_cast<double>(best_inliers) / n, k, options.confidence);
  }
  result.num_iterations = iteration;
  if (best_inliers < k) {
    result.message =
        fmt::format("no consensus: best model has {} inliers of {}, need {}", best_inliers, n, k);
    return result;
  }
  // The final polish on the consensus set (also when local optimisation is off).
  internal::RefineOnInliers(estimator, n, threshold2, kLocalRounds, &best, &best_cost,
                            &best_inliers);
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (estimator.SquaredResidual(best, i) <= threshold2) {
      result.inlier_mask[static_cast<size_t>(i)] = 1;
      ++count;
    }
  }
  result.num_inliers = count;
  result.model = best;
  if (count < k) {
    result.message = fmt::format("refined model keeps {} inliers of {}, need {}", count, n, k);
    return result;
  }
  result.success = true;
  return result;
}

}  // namespace mavis
