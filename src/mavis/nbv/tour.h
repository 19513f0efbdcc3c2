#pragma once

// Ordering views into a flight: an open tour from a start position through every view
// (nearest neighbour, then 2-opt and single-view moves until none shortens it), and safe
// connections between positions that keep the flight above the reconstructed model.

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "mavis/nbv/height_map.h"

namespace mavis::nbv {

using TravelCost = std::function<double(const Eigen::Vector3d&, const Eigen::Vector3d&)>;

// The order (a permutation of 0..points.size()-1) of an open path start -> points[order[0]] ->
// ... ; `cost` defaults to the Euclidean distance. Deterministic.
std::vector<int> OrderTour(const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& points,
                           const TravelCost& cost = {});

// Length of the open path start -> points[order[0]] -> ... under `cost` (Euclidean by default).
double TourLength(const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& points,
                  const std::vector<int>& order, const TravelCost& cost = {});

// How to fly between two positions without coming closer to the model than the clearance.
struct SafeTravelOptions {
  double clearance_m = 1.5;  // vertical, above the model
  double radius_m = 1.0;     // horizontal extent of the clearance
  // Altitude that is clear everywhere (at least the model's top plus the clearance); detours
  // climb to it.
  double cruise_z_m = 10.0;
};

// Waypoints after `a` up to and including `b`: [b] when the straight segment is clear, else up
// to the cruise altitude above a, across, and down onto b. b itself is assumed safe (a chosen
// view); the descent above it is then clear because the height map holds the model's top.
std::vector<Eigen::Vector3d> SafeConnection(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                            const HeightMap& height_map,
                                            const SafeTravelOptions& options);

// Length of SafeConnection(a, b): the travel cost that keeps tours above the model.
double SafeTravelLength(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const HeightMap& height_map, const SafeTravelOptions& options);

double PathLength(const std::vector<Eigen::Vector3d>& path);

}  // namespace mavis::nbv
