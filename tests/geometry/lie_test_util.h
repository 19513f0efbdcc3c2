#pragma once

// Sample points shared by the Lie-group tests: rotation angles where the closed forms switch to
// series or lose precision, and tangent vectors of a given angle in a random direction.

#include <array>
#include <numbers>

#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "test_support.h"

namespace mavis::testing {

// 0 and tiny angles take the series branches; 1e-5 (SO3) and 0.1 (SE3) are where the closed
// forms take over; pi - 1e-6 is where Log has to pick the right hemisphere.
inline constexpr std::array<double, 15> kTestAngles = {
    0.0,  1e-9, 1e-6, 9.999e-6, 1.0001e-5,
    1e-4, 1e-3, 1e-2, 0.0999,   0.1001,
    0.5,  1.0,  2.0,  3.0,      std::numbers::pi - 1e-6};

// An axis-angle vector of exactly `angle` rad about a random axis.
inline Eigen::Vector3d RandomRotationVector(Rng& rng, double angle) {
  return angle * RandomUnitVector(rng);
}

// A vector with entries uniform in [-range, range].
template <int N>
Eigen::Matrix<double, N, 1> UniformVector(Rng& rng, double range) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = rng.Uniform(-range, range);
  return v;
}

}  // namespace mavis::testing
