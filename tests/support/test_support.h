#pragma once

// Helpers shared by the tests: seeded random poses, temporary files, the shared data folder
// and Eigen/pose matchers.

#include <filesystem>
#include <string>
#include <string_view>

#include <gmock/gmock.h>
#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/sim3.h"

namespace mavis::testing {

// ../shared/data relative to the project root (tests run with the project root as working
// directory; MAVIS_SHARED_DATA overrides).
std::filesystem::path SharedDataDir();

// A folder under the system temp dir, unique per test case and process, removed when the
// process ends (MAVIS_KEEP_TEST_DIRS=1 keeps it).
std::filesystem::path TestTempDir();

// Writes `content` to TestTempDir()/name and returns the path.
std::filesystem::path WriteTestFile(const std::string& name, std::string_view content);

Eigen::Vector3d RandomUnitVector(Rng& rng);
SO3d RandomRotation(Rng& rng);
// Rotation of any angle, translation uniform in [-translation_range, translation_range]^3.
SE3d RandomPose(Rng& rng, double translation_range = 5.0);
Sim3d RandomSim3(Rng& rng);

// Central differences of f: R^n -> R^m at x.
template <typename F>
Eigen::MatrixXd NumericJacobian(const F& f, const Eigen::VectorXd& x, double h = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x;
    Eigen::VectorXd xm = x;
    xp(i) += h;
    xm(i) -= h;
    J.col(i) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

MATCHER_P2(MatrixNear, expected, tol,
           ::testing::PrintToString(expected.eval()) + " within " + ::testing::PrintToString(tol)) {
  if (arg.rows() != expected.rows() || arg.cols() != expected.cols()) return false;
  const double err = (arg - expected).cwiseAbs().maxCoeff();
  *result_listener << "max abs difference " << err;
  return err <= tol;
}

MATCHER_P2(PoseNear, expected, tol, "pose within " + ::testing::PrintToString(tol)) {
  const double err = (arg.inverse() * expected).Log().norm();
  *result_listener << "|Log(arg^-1 expected)| = " << err;
  return err <= tol;
}

}  // namespace mavis::testing
