#include "mavis/geometry/bundle_adjustment.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/geometry/umeyama.h"
#include "optimization_scenes.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::PerturbPose;
using ::mavis::testing::Project;
using ::testing::HasSubstr;

constexpr double kFocalPx = 500.0;
constexpr double kDegToRad = std::numbers::pi / 180.0;

struct Scene {
  std::vector<SE3d> T_cam_world;
  std::vector<Eigen::Vector3d> points_world;
  BundleProblem problem;  // perturbed start, noisy observations
};

Eigen::Vector3d Center(const SE3d& T_cam_world) { return T_cam_world.inverse().translation(); }

// Ten cameras 0.5 m apart along x looking along +z (a few degrees of random rotation) at 300
// points 4-10 m away; observations with 1 px noise (f = 500 px) in every camera that sees the
// point, about 2600 in all. The
// start: poses 2 deg / 0.1 m off except the gauge (pose 0, and pose 1's centre), points 0.1 m.
Scene MakeScene(std::uint64_t seed, int num_poses = 10, int num_points = 300,
                double noise_px = 1.0) {
  Rng rng(seed);
  Scene scene;
  for (int i = 0; i < num_poses; ++i) {
    const SE3d T_world_cam(SO3d::Exp(3.0 * kDegToRad * rng.Gaussian3()),
                           Eigen::Vector3d(0.5 * i, rng.Gaussian(0.0, 0.05), 0.0));
    scene.T_cam_world.push_back(T_world_cam.inverse());
  }
  for (int j = 0; j < num_points; ++j) {
    scene.points_world.emplace_back(rng.Uniform(-2.0, 6.5), rng.Uniform(-2.0, 2.0),
                                    rng.Uniform(4.0, 10.0));
  }
  BundleProblem& problem = scene.problem;
  for (int i = 0; i < num_poses; ++i) {
    const SE3d& T = scene.T_cam_world[i];
    for (int j = 0; j < num_points; ++j) {
      const Eigen::Vector2d x = Project(T, scene.points_world[j]);
      if (x.cwiseAbs().maxCoeff() > 0.7) continue;
      const Eigen::Vector2d noise = noise_px * Eigen::Vector2d(rng.Gaussian(), rng.Gaussian());
      problem.observations.push_back(
          {.pose_index = i, .point_index = j, .x_normalized = x + noise / kFocalPx});
    }
  }
  for (int i = 0; i < num_poses; ++i) {
    const SE3d& T = scene.T_cam_world[i];
    if (i == 0) {
      problem.T_cam_world.push_back(T);
    } else if (i == 1) {
      // Rotate about the centre: the gauge keeps the centre, the rotation must come back.
      const SO3d R = T.rotation() * SO3d::Exp(2.0 * kDegToRad * testing::RandomUnitVector(rng));
      problem.T_cam_world.emplace_back(R, -(R * Center(T)));
    } else {
      problem.T_cam_world.push_back(PerturbPose(rng, T, 2.0 * kDegToRad, 0.1));
    }
  }
  for (const Eigen::Vector3d& p : scene.points_world) {
    problem.points_world.push_back(p + 0.1 / std::sqrt(3.0) * rng.Gaussian3());
  }
  return scene;
}

BundleOptions DefaultOptions() {
  BundleOptions options;
  options.focal_px = kFocalPx;
  return options;
}

struct Errors {
  double max_rotation_deg = 0.0;
  double max_center_m = 0.0;
  double rms_point_m = 0.0;
};

// With `align`, after the similarity that best maps the estimated centres and points onto the
// truth: the gauge (here fixed by a single baseline) otherwise dominates the errors.
Errors ErrorsAgainstTruth(const Scene& scene, const BundleProblem& estimate, bool align = false) {
  Sim3d S_truth_est;
  if (align) {
    std::vector<Eigen::Vector3d> source = estimate.points_world;
    std::vector<Eigen::Vector3d> target = scene.points_world;
    for (std::size_t i = 0; i < scene.T_cam_world.size(); ++i) {
      source.push_back(Center(estimate.T_cam_world[i]));
      target.push_back(Center(scene.T_cam_world[i]));
    }
    const UmeyamaResult alignment = AlignUmeyama(source, target, /*with_scale=*/true);
    MAVIS_CHECK(alignment.ok, "{}", alignment.reason);
    S_truth_est = alignment.S_target_source;
  }
  const SO3d& R_align = S_truth_est.rotation();
  Errors e;
  for (std::size_t i = 0; i < scene.T_cam_world.size(); ++i) {
    const SE3d& T = scene.T_cam_world[i];
    const SO3d R_est = estimate.T_cam_world[i].rotation() * R_align.inverse();
    e.max_rotation_deg =
        std::max(e.max_rotation_deg, (T.rotation().inverse() * R_est).angle() / kDegToRad);
    e.max_center_m = std::max(e.max_center_m,
                              (Center(T) - S_truth_est * Center(estimate.T_cam_world[i])).norm());
  }
  double sum = 0.0;
  for (std::size_t j = 0; j < scene.points_world.size(); ++j) {
    sum += (scene.points_world[j] - S_truth_est * estimate.points_world[j]).squaredNorm();
  }
  e.rms_point_m = std::sqrt(sum / scene.points_world.size());
  return e;
}

TEST(AdjustBundle, RecoversPerturbedSceneWithFreeGauge) {
  Scene scene = MakeScene(/*seed=*/31);
  const Errors before = ErrorsAgainstTruth(scene, scene.problem);
  const SE3d T0 = scene.problem.T_cam_world[0];
  const Eigen::Vector3d c1 = Center(scene.problem.T_cam_world[1]);
  const BundleReport report = AdjustBundle(&scene.problem, DefaultOptions());
  ASSERT_TRUE(report.success) << report.message;
  EXPECT_GT(before.max_rotation_deg, 1.0);
  // 1 px at f = 500 px and 4.5 m of baseline for points up to 10 m deep: depth errors of a few
  // centimetres, and camera rotations that trade against their centres (narrow field of view).
  // Measured at seed 31: 0.11 deg, 13 mm, 35 mm up to a similarity; 0.07 deg, 16 mm, 41 mm in
  // the gauge of pose 0 and pose 1's centre. The bounds leave a factor 2.5.
  const Errors aligned = ErrorsAgainstTruth(scene, scene.problem, /*align=*/true);
  EXPECT_LT(aligned.max_rotation_deg, 0.3);
  EXPECT_LT(aligned.max_center_m, 0.035);
  EXPECT_LT(aligned.rms_point_m, 0.09);
  const Errors after = ErrorsAgainstTruth(scene, scene.problem);
  EXPECT_LT(after.max_rotation_deg, 0.2);
  EXPECT_LT(after.max_center_m, 0.04);
  EXPECT_LT(after.rms_point_m, 0.1);
  // Gauge: pose 0 untouched, pose 1 kept its centre.
  EXPECT_EQ(scene.problem.T_cam_world[0].matrix(), T0.matrix());
  EXPECT_LT((Center(scene.problem.T_cam_world[1]) - c1).norm(), 1e-9);
  // Whitened 2D residuals of unit noise: rms sqrt(2 (1 - dof / m)), about 1.3 here.
  EXPECT_GT(report.initial_rms_px, 10.0);
  EXPECT_GT(report.final_rms_px, 1.1);
  EXPECT_LT(report.final_rms_px, 1.45);
  EXPECT_EQ(report.errors_px.size(), scene.problem.observations.size());
  EXPECT_EQ(report.num_residuals, 2 * static_cast<int>(scene.problem.observations.size()));
  EXPECT_GT(report.time_s, 0.0);
}

TEST(AdjustBundle, ExactOnNoiseFreeScene) {
  Scene scene = MakeScene(/*seed=*/30, /*num_poses=*/10, /*num_points=*/300, /*noise_px=*/0.0);
  BundleOptions options = DefaultOptions();
  options.function_tolerance = 1e-12;
  options.max_iterations = 50;
  const BundleReport report = AdjustBundle(&scene.problem, options);
  ASSERT_TRUE(report.success) << report.message;
  const Errors errors = ErrorsAgainstTruth(scene, scene.problem);
  EXPECT_LT(errors.max_rotation_deg, 1e-6);
  EXPECT_LT(errors.max_center_m, 1e-6);
  EXPECT_LT(errors.rms_point_m, 1e-6);
  EXPECT_LT(report.final_rms_px, 1e-4);
}

TEST(AdjustBundle, FixedPosesAndPointsStayFixed) {
  Scene scene = MakeScene(/*seed=*/32);
  BundleProblem& problem = scene.problem;
  problem.pose_fixed.assign(problem.T_cam_world.size(), 0);
  problem.pose_fixed[0] = 1;
  problem.pose_fixed[5] = 1;  // fixed at its perturbed value
  problem.T_cam_world[1] = scene.T_cam_world[1];
  problem.pose_fixed[1] = 1;
  problem.point_fixed.assign(problem.points_world.size(), 0);
  problem.point_fixed[7] = 1;
  const BundleProblem input = problem;
  const BundleReport report = AdjustBundle(&problem, DefaultOptions());
  ASSERT_TRUE(report.success) << report.message;
  for (int i : {0, 1, 5}) {
    EXPECT_EQ(problem.T_cam_world[i].matrix(), input.T_cam_world[i].matrix()) << "pose " << i;
  }
  EXPECT_EQ(problem.points_world[7], input.points_world[7]);
  EXPECT_NE(problem.T_cam_world[4].matrix(), input.T_cam_world[4].matrix());
  EXPECT_LT(report.final_rms_px, report.initial_rms_px);
}

TEST(AdjustBundle, PosePriorsFixTheGauge) {
  Scene scene = MakeScene(/*seed=*/33);
  BundleProblem& problem = scene.problem;
  Rng rng(/*seed=*/34);
  for (std::size_t i = 0; i < 2; ++i) {
    problem.T_cam_world[i] = PerturbPose(rng, scene.T_cam_world[i], 2.0 * kDegToRad, 0.1);
  }
  for (int i = 0; i < static_cast<int>(problem.T_cam_world.size()); ++i) {
    problem.pose_priors.push_back({.pose_index = i,
                                   .T_cam_world = scene.T_cam_world[i],
                                   .sigma_position_m = 0.005,
                                   .sigma_rotation_rad = 0.1 * kDegToRad});
  }
  const BundleReport report = AdjustBundle(&problem, DefaultOptions());
  ASSERT_TRUE(report.success) << report.message;
  // The priors, not a fixed pose, hold the frame: poses 0 and 1 came back to the truth
  // (measured: 4.5 mm, 0.058 deg).
  const Errors errors = ErrorsAgainstTruth(scene, problem);
  EXPECT_LT(errors.max_center_m, 0.012);
  EXPECT_LT(errors.max_rotation_deg, 0.15);
}

TEST(AdjustBundle, TightPriorPullsItsPose) {
  Scene scene = MakeScene(/*seed=*/33);
  BundleProblem& problem = scene.problem;
  // Pose 4's centre 5 cm off its truth with 0.1 mm sigma; the observations disagree.
  const Eigen::Vector3d offset(0.05, 0.0, 0.0);
  const SO3d& R = scene.T_cam_world[4].rotation();
  problem.pose_priors.push_back(
      {.pose_index = 4,
       .T_cam_world = SE3d(R, -(R * (Center(scene.T_cam_world[4]) + offset))),
       .sigma_position_m = 1e-4,
       .sigma_rotation_rad = 1.0});
  problem.pose_fixed.assign(problem.T_cam_world.size(), 0);
  problem.pose_fixed[0] = 1;
  ASSERT_TRUE(AdjustBundle(&problem, DefaultOptions()).success);
  const Eigen::Vector3d c4 = Center(problem.T_cam_world[4]);
  EXPECT_LT((c4 - Center(scene.T_cam_world[4]) - offset).norm(), 0.002);
}

TEST(AdjustBundle, HuberResistsOutliers) {
  Scene clean = MakeScene(/*seed=*/35);
  Scene dirty = clean;
  Rng rng(/*seed=*/36);
  std::vector<std::size_t> outliers;
  for (std::size_t k = 0; k < dirty.problem.observations.size(); k += 20) {
    const double angle = rng.Uniform(0.0, 2.0 * std::numbers::pi);
    dirty.problem.observations[k].x_normalized +=
        rng.Uniform(20.0, 40.0) / kFocalPx * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    outliers.push_back(k);
  }
  Scene least_squares = dirty;
  BundleOptions l2 = DefaultOptions();
  l2.huber_px = 1e9;
  ASSERT_TRUE(AdjustBundle(&clean.problem, DefaultOptions()).success);
  const BundleReport report = AdjustBundle(&dirty.problem, DefaultOptions());
  ASSERT_TRUE(report.success);
  ASSERT_TRUE(AdjustBundle(&least_squares.problem, l2).success);
  const Errors e_clean = ErrorsAgainstTruth(clean, clean.problem);
  const Errors e_huber = ErrorsAgainstTruth(dirty, dirty.problem);
  const Errors e_l2 = ErrorsAgainstTruth(least_squares, least_squares.problem);
  EXPECT_LT(e_huber.max_center_m, 2.0 * e_clean.max_center_m + 0.002);
  EXPECT_LT(e_huber.rms_point_m, 2.0 * e_clean.rms_point_m);
  EXPECT_LT(e_huber.rms_point_m, 0.5 * e_l2.rms_point_m);
  for (std::size_t k : outliers) EXPECT_GT(report.errors_px[k], 10.0) << "observation " << k;
}

TEST(AdjustBundle, SameResultWithTwoThreads) {
  Scene a = MakeScene(/*seed=*/37);
  Scene b = a;
  BundleOptions two = DefaultOptions();
  two.num_threads = 2;
  ASSERT_TRUE(AdjustBundle(&a.problem, DefaultOptions()).success);
  ASSERT_TRUE(AdjustBundle(&b.problem, two).success);
  for (std::size_t i = 0; i < a.problem.T_cam_world.size(); ++i) {
    EXPECT_THAT(b.problem.T_cam_world[i], testing::PoseNear(a.problem.T_cam_world[i], 1e-9));
  }
}

TEST(AdjustBundle, LeavesUnobservedBlocksAlone) {
  Scene scene = MakeScene(/*seed=*/38);
  scene.problem.points_world.emplace_back(1.0, 2.0, 3.0);
  scene.problem.T_cam_world.emplace_back(SO3d::RotX(0.3), Eigen::Vector3d(1.0, 2.0, 3.0));
  const BundleProblem input = scene.problem;
  ASSERT_TRUE(AdjustBundle(&scene.problem, DefaultOptions()).success);
  EXPECT_EQ(scene.problem.points_world.back(), input.points_world.back());
  EXPECT_EQ(scene.problem.T_cam_world.back().matrix(), input.T_cam_world.back().matrix());
}

TEST(AdjustBundle, RejectsBadInput) {
  const Scene scene = MakeScene(/*seed=*/39, /*num_poses=*/3, /*num_points=*/20);
  {
    BundleProblem p = scene.problem;
    p.points_world[3].x() = std::nan("");
    EXPECT_THROW(AdjustBundle(&p, DefaultOptions()), std::logic_error);
  }
  {
    BundleProblem p = scene.problem;
    p.observations[2].point_index = 20;
    EXPECT_THAT([&] { AdjustBundle(&p, DefaultOptions()); },
                ::testing::ThrowsMessage<std::logic_error>(HasSubstr("point index 20 of 20")));
  }
  {
    BundleProblem p = scene.problem;
    p.observations[0].pose_index = -1;
    EXPECT_THROW(AdjustBundle(&p, DefaultOptions()), std::logic_error);
  }
  {
    BundleProblem p = scene.problem;
    p.pose_fixed.assign(2, 0);
    EXPECT_THROW(AdjustBundle(&p, DefaultOptions()), std::logic_error);
  }
  {
    BundleProblem p = scene.problem;
    PosePrior prior;
    prior.sigma_position_m = 0.0;
    p.pose_priors.push_back(prior);
    EXPECT_THROW(AdjustBundle(&p, DefaultOptions()), std::logic_error);
  }
  {
    BundleProblem p = scene.problem;
    p.observations.clear();
    const BundleReport report = AdjustBundle(&p, DefaultOptions());
    EXPECT_FALSE(report.success);
    EXPECT_THAT(report.message, HasSubstr("no observations"));
  }
  BundleOptions bad = DefaultOptions();
  bad.num_threads = 0;
  EXPECT_THROW(bad.Check(), InvalidOptions);
}

}  // namespace
}  // namespace mavis
