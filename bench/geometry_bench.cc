// Costs of the SO3/SE3/Sim3 primitives that every estimator calls in its inner loops.
// Each benchmark cycles through a fixed pool of seeded random inputs so that the compiler cannot
// fold the work and the branch predictor sees varied angles.

#include <array>
#include <cmath>
#include <cstddef>

#include <benchmark/benchmark.h>

#include "mavis/base/rng.h"
#include "mavis/geometry/manifolds.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/sim3.h"
#include "mavis/geometry/so3.h"

namespace mavis {
namespace {

constexpr std::size_t kPoolSize = 256;  // a power of two: the index wraps with a mask

SO3d RandomRotation(Rng& rng) {
  return SO3d(Eigen::Quaterniond(rng.Gaussian(), rng.Gaussian(), rng.Gaussian(), rng.Gaussian()));
}

SE3d RandomPose(Rng& rng) { return {RandomRotation(rng), rng.Gaussian3(3.0)}; }

Sim3d RandomSim3(Rng& rng) {
  const SE3d T = RandomPose(rng);
  return {std::exp(rng.Uniform(-1.0, 1.0)), T.rotation(), T.translation()};
}

template <typename T, typename Make>
std::array<T, kPoolSize> MakePool(Make make, std::uint64_t seed) {
  Rng rng(seed);
  std::array<T, kPoolSize> pool;
  for (T& x : pool) x = make(rng);
  return pool;
}

void BM_SE3Compose(benchmark::State& state) {
  const auto a = MakePool<SE3d>(RandomPose, 1);
  const auto b = MakePool<SE3d>(RandomPose, 2);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(a[i] * b[i]);
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SE3Compose);

void BM_SE3Inverse(benchmark::State& state) {
  const auto a = MakePool<SE3d>(RandomPose, 3);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(a[i].inverse());
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SE3Inverse);

void BM_SE3ActOnPoint(benchmark::State& state) {
  const auto a = MakePool<SE3d>(RandomPose, 4);
  const auto p = MakePool<Eigen::Vector3d>([](Rng& rng) { return rng.Gaussian3(5.0); }, 5);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(a[i] * p[i]);
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SE3ActOnPoint);

// The same action through the 3x3 matrix, which is how a hot loop over many points uses a pose.
void BM_SE3ActOnPointViaMatrix(benchmark::State& state) {
  const auto a = MakePool<SE3d>(RandomPose, 4);
  const auto p = MakePool<Eigen::Vector3d>([](Rng& rng) { return rng.Gaussian3(5.0); }, 5);
  const Eigen::Matrix3d R = a[0].rotation().matrix();
  const Eigen::Vector3d t = a[0].translation();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Eigen::Vector3d(R * p[i] + t));
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SE3ActOnPointViaMatrix);

void BM_SE3Exp(benchmark::State& state) {
  const auto xi = MakePool<SE3d::Tangent>(
      [](Rng& rng) {
        SE3d::Tangent v;
        v << rng.Gaussian3(), rng.Gaussian3(1.0);
        return v;
      },
      6);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SE3d::Exp(xi[i]));
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SE3Exp);

void BM_SE3Log(benchmark::State& state) {
  const auto a = MakePool<SE3d>(RandomPose, 7);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(a[i].Log());
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SE3Log);

void BM_SE3LeftJacobian(benchmark::State& state) {
  const auto a = MakePool<SE3d>(RandomPose, 8);
  std::array<SE3d::Tangent, kPoolSize> xi;
  for (std::size_t k = 0; k < kPoolSize; ++k) xi[k] = a[k].Log();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SE3d::LeftJacobian(xi[i]));
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SE3LeftJacobian);

void BM_SO3Exp(benchmark::State& state) {
  const auto w = MakePool<Eigen::Vector3d>([](Rng& rng) { return rng.Gaussian3(1.0); }, 9);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SO3d::Exp(w[i]));
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SO3Exp);

void BM_SO3Log(benchmark::State& state) {
  const auto a = MakePool<SO3d>(RandomRotation, 10);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(a[i].Log());
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SO3Log);

void BM_Sim3Compose(benchmark::State& state) {
  const auto a = MakePool<Sim3d>(RandomSim3, 11);
  const auto b = MakePool<Sim3d>(RandomSim3, 12);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(a[i] * b[i]);
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_Sim3Compose);

void BM_Sim3Log(benchmark::State& state) {
  const auto a = MakePool<Sim3d>(RandomSim3, 13);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(a[i].Log());
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_Sim3Log);

void BM_SE3ManifoldPlus(benchmark::State& state) {
  const auto a = MakePool<SE3d>(RandomPose, 14);
  std::array<std::array<double, kSE3ParameterSize>, kPoolSize> x;
  for (std::size_t k = 0; k < kPoolSize; ++k) x[k] = SE3ToParameters(a[k]);
  const std::array<double, 6> delta = {1e-3, -2e-3, 5e-4, 1e-3, 2e-3, -1e-3};
  const SE3Manifold manifold;
  std::array<double, kSE3ParameterSize> out{};
  std::size_t i = 0;
  for (auto _ : state) {
    manifold.Plus(x[i].data(), delta.data(), out.data());
    benchmark::DoNotOptimize(out);
    i = (i + 1) & (kPoolSize - 1);
  }
}
BENCHMARK(BM_SE3ManifoldPlus);

}  // namespace
}  // namespace mavis
