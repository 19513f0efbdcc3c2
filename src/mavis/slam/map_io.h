#pragma once

// The SLAM map on disk: a versioned little-endian binary format. Layout: magic "MAVISMAP",
// uint32 version, camera width and height, id counters, the keyframes (pose, observations,
// thumbnail, ORB descriptors) and the points (position, covariance, observations, counters),
// then the end marker "MAPEND!!". Reading checks the magic, the version, every count against a
// bound and the bytes left, every cross reference (a point's keyframe and observation index),
// and the end marker; anything else is an InputError naming `name` and what is wrong
// ("truncated in keyframe 3 of 10 (observations)", "not a mavis slam map").

#include <cstdint>
#include <iosfwd>
#include <string>

#include "mavis/slam/map.h"

namespace mavis::slam {

inline constexpr std::uint32_t kMapFormatVersion = 1;

struct MapFileHeader {
  int camera_width = 0;
  int camera_height = 0;
};

void WriteMap(const Map& map, const MapFileHeader& header, std::ostream& out);
// Replaces *map. `name` (a file name, or "map stream") prefixes the error messages.
MapFileHeader ReadMap(std::istream& in, const std::string& name, Map* map);

}  // namespace mavis::slam
