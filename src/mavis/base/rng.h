#pragma once

// A seeded random number generator whose streams are identical on every platform and standard
// library (std::normal_distribution is not: its algorithm is implementation-defined). Each noise
// source owns its own Rng, so adding a sensor never changes another sensor's noise.

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace mavis {

class Rng {
 public:
  explicit Rng(std::uint64_t seed);

  std::uint64_t NextU64();
  // Uniform in [0, 1).
  double Uniform();
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi], both inclusive.
  std::int64_t UniformInt(std::int64_t lo, std::int64_t hi);
  double Gaussian(double mean = 0.0, double sigma = 1.0);
  Eigen::Vector3d Gaussian3(double sigma = 1.0);

  // An independent generator derived from this one's seed and `stream`.
  Rng Fork(std::uint64_t stream) const;

 private:
  std::array<std::uint64_t, 4> state_{};  // xoshiro256**
  std::uint64_t seed_ = 0;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace mavis
