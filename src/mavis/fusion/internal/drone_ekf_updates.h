#pragma once

// The measurement updates of DroneEkf (drone_ekf.h) as free functions on one filter copy
// (DroneEkf::Core): each is a chi-square gated EKF update in Joseph form that reports its NIS.
// The filter applies them on first arrival, on replay (plan B) and while dead-reckoning
// (plan C); a gate of infinity applies the update unconditionally.

#include <array>
#include <cmath>

#include "mavis/fusion/drone_ekf.h"

namespace mavis::fusion::internal {

inline bool FiniteSigma(double sigma) { return std::isfinite(sigma) && sigma > 0.0; }

// Heading-frame velocity (the body velocity rotated by -yaw).
EkfPartResult UpdateVelocity(DroneEkf::Core& c, const DroneEkf::Observation& o, double gate);
// Roll, pitch and, with o.has_yaw, yaw; gated by gates[2] or gates[3] when `gated`.
EkfPartResult UpdateAttitude(DroneEkf::Core& c, const DroneEkf::Observation& o,
                             const std::array<double, 7>& gates, bool gated);
// Sonar height above the floor, whose offset c.floor_offset_m holds.
EkfPartResult UpdateHeight(DroneEkf::Core& c, double height_m, double sigma_m, double gate);
// A SLAM pose T_map_body through the attached map frame S_world_map.
EkfPartResult UpdateSlam(DroneEkf::Core& c, const DroneEkf::Observation& o, double gate);
// Attaches the map frame at this SLAM pose (at the anchor when one is given, which the pose
// then updates ungated).
EkfPartResult AttachMapAndUpdate(DroneEkf::Core& c, const DroneEkf::Observation& o,
                                 bool gravity_aligned, const MapAnchor* anchor);

}  // namespace mavis::fusion::internal
