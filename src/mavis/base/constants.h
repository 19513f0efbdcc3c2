#pragma once

// Physical constants shared by the simulator and the estimators (SI units).

namespace mavis {

// Standard gravity (m/s^2), along -z of the world frame (docs/conventions.md).
inline constexpr double kStandardGravity = 9.80665;

}  // namespace mavis
