#include "mavis/geometry/bundle_adjustment.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>
#include <ceres/types.h>
#include <fmt/format.h>
#include <Eigen/Geometry>

#include "mavis/base/errors.h"
#include "mavis/geometry/manifolds.h"

namespace mavis {

namespace {

// Below this many free poses the reduced camera system is small enough for a dense solve.
constexpr int kMaxPosesForDenseSchur = 40;

// Whitened reprojection error of a world point in a pose block [qx qy qz qw tx ty tz]:
// (focal / sigma) (project(R p + t) - x), i.e. pixels over sigma.
struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector2d& x, double scale) : x_normalized(x), scale(scale) {}

  template <typename T>
  bool operator()(const T* pose, const T* point, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose + 4);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(point);
    const Eigen::Matrix<T, 3, 1> pc = q * p + t;
    residual[0] = T(scale) * (pc.x() / pc.z() - T(x_normalized.x()));
    residual[1] = T(scale) * (pc.y() / pc.z() - T(x_normalized.y()));
    return true;
  }

  Eigen::Vector2d x_normalized;
  double scale;
};

// Prior on a pose block: camera centre (metres over sigma) and rotation (Log of R_prior^-1 R,
// radians over sigma). The centre rather than t: t = -R c mixes rotation into translation.
struct PosePriorCost {
  PosePriorCost(const SE3d& T_prior, double sigma_position_m, double sigma_rotation_rad)
      : q_prior(T_prior.rotation().quaternion()),
        center_prior(T_prior.inverse().translation()),
        inv_sigma_position(1.0 / sigma_position_m),
        inv_sigma_rotation(1.0 / sigma_rotation_rad) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose + 4);
    const Eigen::Matrix<T, 3, 1> center = -(q.conjugate() * t);
    for (int i = 0; i < 3; ++i) {
      residual[i] = T(inv_sigma_position) * (center(i) - T(center_prior(i)));
    }
    const Eigen::Quaternion<T> dq = q_prior.cast<T>().conjugate() * q;
    // Same hemisphere as the identity, so that the angle-axis is the short way round.
    const T sign = dq.w() < T(0) ? T(-1) : T(1);
    const T dq_wxyz[4] = {sign * dq.w(), sign * dq.x(), sign * dq.y(), sign * dq.z()};
    T angle_axis[3];
    ceres::QuaternionToAngleAxis(dq_wxyz, angle_axis);
    for (int i = 0; i < 3; ++i) residual[3 + i] = T(inv_sigma_rotation) * angle_axis[i];
    return true;
  }

  Eigen::Quaterniond q_prior;
  Eigen::Vector3d center_prior;
  double inv_sigma_position;
  double inv_sigma_rotation;
};

// A pose whose camera centre stays put: Plus(x, phi) = (R Exp(phi), -R Exp(phi) c) with
// c = -R^T t. Fixes the gauge's translation and scale on the second pose while its rotation
// stays free.
class FixedCenterPoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kSE3ParameterSize; }
  int TangentSize() const override { return 3; }

  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    const SE3d T = SE3FromParameters(x);
    const Eigen::Vector3d center = T.inverse().translation();
    const SO3d R = T.rotation() * SO3d::Exp(Eigen::Map<const Eigen::Vector3d>(delta));
    SE3ToParameters(SE3d(R, -(R * center)), x_plus_delta);
    return true;
  }

  // d q / d phi as for SO3 (half the right-multiplication matrix), and
  // t(phi) = R Exp(phi) R^T t = t - R [R^T t]x phi to first order.
  bool PlusJacobian(const double* x, double* jacobian) const override {
    const Eigen::Map<const Eigen::Quaterniond> q(x);
    const Eigen::Map<const Eigen::Vector3d> t(x + 4);
    Eigen::Map<Eigen::Matrix<double, 7, 3, Eigen::RowMajor>> J(jacobian);
    J.topRows<3>() = 0.5 * (q.w() * Eigen::Matrix3d::Identity() + SO3d::Hat(q.vec()));
    J.row(3) = -0.5 * q.vec().transpose();
    const Eigen::Matrix3d R = q.toRotationMatrix();
    J.bottomRows<3>() = -R * SO3d::Hat(R.transpose() * t);
    return true;
  }

  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    Eigen::Map<Eigen::Vector3d> out(y_minus_x);
    out = (SO3FromParameters(x).inverse() * SO3FromParameters(y)).Log();
    return true;
  }

  bool MinusJacobian(const double* x, double* jacobian) const override {
    const Eigen::Map<const Eigen::Quaterniond> q(x);
    Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>> J(jacobian);
    J.setZero();
    J.leftCols<3>() = 2.0 * (q.w() * Eigen::Matrix3d::Identity() - SO3d::Hat(q.vec()));
    J.col(3) = -2.0 * q.vec();
    return true;
  }
};

bool PoseIsFinite(const SE3d& T) {
  return T.translation().allFinite() && T.rotation().quaternion().coeffs().allFinite();
}

void CheckProblem(const BundleProblem& problem) {
  const std::size_t num_poses = problem.T_cam_world.size();
  const std::size_t num_points = problem.points_world.size();
  MAVIS_CHECK(problem.pose_fixed.empty() || problem.pose_fixed.size() == num_poses,
              "pose_fixed has {} entries for {} poses", problem.pose_fixed.size(), num_poses);
  MAVIS_CHECK(problem.point_fixed.empty() || problem.point_fixed.size() == num_points,
              "point_fixed has {} entries for {} points", problem.point_fixed.size(), num_points);
  for (std::size_t i = 0; i < num_poses; ++i) {
    MAVIS_CHECK(PoseIsFinite(problem.T_cam_world[i]), "pose {} is not finite", i);
  }
  for (std::size_t i = 0; i < num_points; ++i) {
    MAVIS_CHECK(problem.points_world[i].allFinite(), "point {} is not finite", i);
  }
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    const BundleObservation& obs = problem.observations[i];
    MAVIS_CHECK(obs.pose_index >= 0 && static_cast<std::size_t>(obs.pose_index) < num_poses,
                "observation {}: pose index {} of {}", i, obs.pose_index, num_poses);
    MAVIS_CHECK(obs.point_index >= 0 && static_cast<std::size_t>(obs.point_index) < num_points,
                "observation {}: point index {} of {}", i, obs.point_index, num_points);
    MAVIS_CHECK(obs.x_normalized.allFinite(), "observation {} is not finite", i);
    MAVIS_CHECK(obs.sigma_px > 0.0 && std::isfinite(obs.sigma_px), "observation {}: sigma_px = {}",
                i, obs.sigma_px);
  }
  for (std::size_t i = 0; i < problem.pose_priors.size(); ++i) {
    const PosePrior& prior = problem.pose_priors[i];
    MAVIS_CHECK(prior.pose_index >= 0 && static_cast<std::size_t>(prior.pose_index) < num_poses,
                "prior {}: pose index {} of {}", i, prior.pose_index, num_poses);
    MAVIS_CHECK(PoseIsFinite(prior.T_cam_world), "prior {} is not finite", i);
    MAVIS_CHECK(prior.sigma_position_m > 0.0 && prior.sigma_rotation_rad > 0.0,
                "prior {}: sigmas {} m, {} rad must be > 0", i, prior.sigma_position_m,
                prior.sigma_rotation_rad);
  }
}

// Pixel reprojection error of every observation (not whitened); +inf behind a camera.
std::vector<double> ReprojectionErrorsPx(const std::vector<double>& pose_params,
                                         const std::vector<double>& point_params,
                                         const std::vector<BundleObservation>& observations,
                                         double focal_px) {
  std::vector<double> errors(observations.size());
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const BundleObservation& obs = observations[i];
    const SE3d T = SE3FromParameters(&pose_params[kSE3ParameterSize * obs.pose_index]);
    const Eigen::Vector3d pc =
        T * Eigen::Map<const Eigen::Vector3d>(&point_params[3 * obs.point_index]);
    errors[i] = pc.z() > 0.0 ? focal_px * (pc.head<2>() / pc.z() - obs.x_normalized).norm()
                             : std::numeric_limits<double>::infinity();
  }
  return errors;
}

// Over the observations in front of their camera.
double Rms(const std::vector<double>& values) {
  double sum = 0.0;
  int count = 0;
  for (double v : values) {
    if (std::isinf(v)) continue;
    sum += v * v;
    ++count;
  }
  return count == 0 ? 0.0 : std::sqrt(sum / count);
}

}  // namespace

void BundleOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(focal_px, 0.0);
  MAVIS_CHECK_OPTION_GT(huber_px, 0.0);
  MAVIS_CHECK_OPTION_GE(max_iterations, 0);
  MAVIS_CHECK_OPTION_GE(num_threads, 1);
  MAVIS_CHECK_OPTION_GT(function_tolerance, 0.0);
}

BundleReport AdjustBundle(BundleProblem* problem, const BundleOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  MAVIS_CHECK(problem != nullptr);
  options.Check();
  CheckProblem(*problem);
  BundleReport report;
  const std::size_t num_poses = problem->T_cam_world.size();
  const std::size_t num_points = problem->points_world.size();

  // Parameter blocks in flat arrays, written back after the solve.
  std::vector<double> pose_params(kSE3ParameterSize * num_poses);
  for (std::size_t i = 0; i < num_poses; ++i) {
    SE3ToParameters(problem->T_cam_world[i], &pose_params[kSE3ParameterSize * i]);
  }
  std::vector<double> point_params(3 * num_points);
  for (std::size_t i = 0; i < num_points; ++i) {
    Eigen::Map<Eigen::Vector3d> point(&point_params[3 * i]);
    point = problem->points_world[i];
  }
  const auto pose_block = [&](int i) { return &pose_params[kSE3ParameterSize * i]; };
  const auto point_block = [&](int i) { return &point_params[3 * i]; };
  const auto pose_fixed = [&](int i) {
    return !problem->pose_fixed.empty() && problem->pose_fixed[i];
  };
  const auto point_fixed = [&](int i) {
    return !problem->point_fixed.empty() && problem->point_fixed[i];
  };

  const std::vector<double> initial_errors =
      ReprojectionErrorsPx(pose_params, point_params, problem->observations, options.focal_px);
  report.initial_rms_px = Rms(initial_errors);
  if (problem->observations.empty()) {
    report.message = "no observations";
    report.errors_px = initial_errors;
    return report;
  }

  SE3Manifold se3_manifold;
  FixedCenterPoseManifold fixed_center_manifold;
  ceres::HuberLoss huber(options.huber_px);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);

  // Poses and points are added before their residuals so that the manifolds and the
  // constant flags apply to exactly the blocks that take part.
  std::vector<char> pose_used(num_poses, 0);
  std::vector<char> point_used(num_points, 0);
  for (const BundleObservation& obs : problem->observations) {
    pose_used[obs.pose_index] = 1;
    point_used[obs.point_index] = 1;
  }
  for (const PosePrior& prior : problem->pose_priors) pose_used[prior.pose_index] = 1;

  bool gauge_fixed = !problem->pose_priors.empty();
  for (std::size_t i = 0; i < num_poses; ++i) gauge_fixed |= pose_used[i] && pose_fixed(i);
  for (std::size_t i = 0; i < num_points; ++i) gauge_fixed |= point_used[i] && point_fixed(i);
  int gauge_first = -1;
  int gauge_second = -1;
  if (!gauge_fixed && options.fix_gauge_if_free) {
    for (std::size_t i = 0; i < num_poses && gauge_second < 0; ++i) {
      if (!pose_used[i]) continue;
      (gauge_first < 0 ? gauge_first : gauge_second) = static_cast<int>(i);
    }
  }

  int num_free_poses = 0;
  for (std::size_t i = 0; i < num_poses; ++i) {
    if (!pose_used[i]) continue;
    const int index = static_cast<int>(i);
    const bool second = index == gauge_second;
    ceres_problem.AddParameterBlock(
        pose_block(index), kSE3ParameterSize,
        second ? static_cast<ceres::Manifold*>(&fixed_center_manifold) : &se3_manifold);
    if (pose_fixed(index) || index == gauge_first) {
      ceres_problem.SetParameterBlockConstant(pose_block(index));
    } else {
      ++num_free_poses;
    }
  }
  for (std::size_t i = 0; i < num_points; ++i) {
    if (!point_used[i]) continue;
    ceres_problem.AddParameterBlock(point_block(static_cast<int>(i)), 3);
    if (point_fixed(i)) ceres_problem.SetParameterBlockConstant(point_block(static_cast<int>(i)));
  }

  for (const BundleObservation& obs : problem->observations) {
    auto* cost = new ceres::AutoDiffCostFunction<ReprojectionCost, 2, kSE3ParameterSize, 3>(
        new ReprojectionCost(obs.x_normalized, options.focal_px / obs.sigma_px));
    ceres_problem.AddResidualBlock(cost, &huber, pose_block(obs.pose_index),
                                   point_block(obs.point_index));
  }
  for (const PosePrior& prior : problem->pose_priors) {
    auto* cost = new ceres::AutoDiffCostFunction<PosePriorCost, 6, kSE3ParameterSize>(
        new PosePriorCost(prior.T_cam_world, prior.sigma_position_m, prior.sigma_rotation_rad));
    ceres_problem.AddResidualBlock(cost, nullptr, pose_block(prior.pose_index));
  }

  ceres::Solver::Options solver_options;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.num_threads = options.num_threads;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
  // Points first: the Schur complement eliminates them, leaving the reduced camera system.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (std::size_t i = 0; i < num_points; ++i) {
    if (point_used[i]) ordering->AddElementToGroup(point_block(static_cast<int>(i)), 0);
  }
  for (std::size_t i = 0; i < num_poses; ++i) {
    if (pose_used[i]) ordering->AddElementToGroup(pose_block(static_cast<int>(i)), 1);
  }
  solver_options.linear_solver_ordering = ordering;
  if (num_free_poses <= kMaxPosesForDenseSchur) {
    solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  } else if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
    solver_options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  } else if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
    solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
    solver_options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  } else {
    solver_options.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
  }

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &ceres_problem, &summary);
  report.success = summary.IsSolutionUsable();
  const ceres::LinearSolverType solver = summary.linear_solver_type_used;
  report.message =
      fmt::format("{}; {}", summary.BriefReport(), ceres::LinearSolverTypeToString(solver));
  if (solver == ceres::SPARSE_SCHUR || solver == ceres::SPARSE_NORMAL_CHOLESKY) {
    report.message += fmt::format(" ({})", ceres::SparseLinearAlgebraLibraryTypeToString(
                                               summary.sparse_linear_algebra_library_type));
  }
  report.num_residuals = summary.num_residuals;
  report.num_iterations = static_cast<int>(summary.iterations.size());

  if (report.success) {
    for (std::size_t i = 0; i < num_poses; ++i) {
      if (pose_used[i] && !pose_fixed(static_cast<int>(i))) {
        problem->T_cam_world[i] = SE3FromParameters(pose_block(static_cast<int>(i)));
      }
    }
    for (std::size_t i = 0; i < num_points; ++i) {
      if (point_used[i] && !point_fixed(i)) {
        problem->points_world[i] =
            Eigen::Map<const Eigen::Vector3d>(point_block(static_cast<int>(i)));
      }
    }
    report.errors_px =
        ReprojectionErrorsPx(pose_params, point_params, problem->observations, options.focal_px);
  } else {
    report.errors_px = initial_errors;
  }
  report.final_rms_px = Rms(report.errors_px);
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace mavis
