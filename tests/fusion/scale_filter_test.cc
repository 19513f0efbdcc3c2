#include "mavis/fusion/scale_filter.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "mavis/base/rng.h"

namespace mavis::fusion {
namespace {

constexpr Timestamp kMs = 1'000'000;

TEST(ScaleFilter, RecoversAKnownScaleFromVisionAndVelocity) {
  // Truth: p = A sin(w t) per axis; SLAM sees p / lambda at 30 Hz, navdata v at 200 Hz.
  const double lambda = 2.5;
  const Eigen::Vector3d amp(1.0, 0.7, 0.3), w(0.8, 1.1, 1.5);
  ScaleFilterOptions o;
  o.initial_scale = 1.0;
  o.initial_scale_sigma = 2.0;
  o.initial_position_sigma_m = 1.0;
  // Q is a white acceleration per 5 ms step: the sinusoids accelerate up to 0.85 m/s^2.
  o.accel_sigma_mps2 = 2.0;
  ScaleFilter f(o);
  Rng rng(5);
  f.Initialise(0, Eigen::Vector3d::Zero(), amp.cwiseProduct(w));
  int frame = 1;
  int num_gated = 0, num_updates = 0;
  for (Timestamp t = 5 * kMs; t <= 30000 * kMs; t += 5 * kMs) {
    const double ts = ToSeconds(t);
    const Eigen::Vector3d v = amp.cwiseProduct(w).cwiseProduct((w * ts).array().cos().matrix());
    const FilterStatus sv = f.UpdateVelocity(t, v + rng.Gaussian3(o.velocity_sigma_mps));
    ASSERT_TRUE(sv == FilterStatus::kAccepted || sv == FilterStatus::kRejectedByGate);
    num_gated += sv == FilterStatus::kRejectedByGate;
    ++num_updates;
    if (t >= frame * 33 * kMs) {
      ++frame;
      const Eigen::Vector3d p = amp.cwiseProduct((w * ts).array().sin().matrix());
      const FilterStatus s =
          f.UpdateVision(t, p / lambda + rng.Gaussian3(o.vision_position_sigma_m / lambda));
      ASSERT_TRUE(s == FilterStatus::kAccepted || s == FilterStatus::kRejectedByGate);
      num_gated += s == FilterStatus::kRejectedByGate;
      ++num_updates;
    }
  }
  // The gate is per axis at 99.9 %: a few in a thousand updates (of any axis) are gated.
  EXPECT_LT(num_gated, num_updates / 100);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.axis(i).scale(), lambda, 0.02 * lambda) << i;
  EXPECT_NEAR(f.scale(), lambda, 0.01 * lambda);
  EXPECT_LT(std::abs(f.scale() - lambda), 4.0 * f.scale_sigma());
}

TEST(ScaleFilter, BadInputLeavesTheStateUnchanged) {
  ScaleFilter f;
  EXPECT_EQ(f.UpdateVelocity(0, Eigen::Vector3d::Zero()), FilterStatus::kNotInitialised);
  f.Initialise(10 * kMs, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ASSERT_EQ(f.UpdateVelocity(20 * kMs, Eigen::Vector3d(0.1, 0, 0)), FilterStatus::kAccepted);
  const Eigen::Vector3d p = f.p_world();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(f.UpdateVelocity(30 * kMs, Eigen::Vector3d(nan, 0, 0)), FilterStatus::kInvalidInput);
  EXPECT_EQ(f.UpdateVision(30 * kMs, Eigen::Vector3d(0, nan, 0)), FilterStatus::kInvalidInput);
  EXPECT_EQ(f.UpdateVelocity(15 * kMs, Eigen::Vector3d::Zero()), FilterStatus::kOutOfOrder);
  EXPECT_EQ(f.t_ns(), 20 * kMs);
  EXPECT_EQ(f.p_world(), p);
}

}  // namespace
}  // namespace mavis::fusion
