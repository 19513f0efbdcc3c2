#pragma once

// Rotations read from files: a file states a rotation with a few digits, so it is close to, not
// on, SO(3). Small deviations are projected away; large ones mean the file holds something else
// (a scaled matrix, a wrong column order) and are input errors.

#include <cstdint>
#include <filesystem>

#include <Eigen/Core>

#include "mavis/geometry/so3.h"

namespace mavis::io::internal {

// Largest tolerated | |q| - 1 | and max |R R^T - I|; 4-decimal TUM files reach 1e-4.
inline constexpr double kRotationTolerance = 1e-3;

// Normalises q; throws InputError(path, line) when its norm is off by more than the tolerance.
SO3d RotationFromQuaternion(const Eigen::Quaterniond& q, const std::filesystem::path& path,
                            std::int64_t line);

// Projects R onto SO(3) (nearest rotation in the Frobenius norm); throws InputError(path, line)
// for reflections and matrices further than the tolerance from orthonormal.
SO3d RotationFromMatrix(const Eigen::Matrix3d& R, const std::filesystem::path& path,
                        std::int64_t line);

}  // namespace mavis::io::internal
