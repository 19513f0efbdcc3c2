#include "mavis/sim/scene_markers.h"

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/features/april_tag.h"
#include "mavis/sim/mesh_primitives.h"

namespace mavis::sim {

int AddAprilTagPlate(SceneBuilder* builder, const MarkerPlacement& marker) {
  MAVIS_CHECK_OPTION_GT(marker.size_m, 0.0);
  constexpr int kBorderBits = 2;
  constexpr int kPixelsPerBit = 16;
  const std::string name = fmt::format("marker{}", marker.id);
  const int texture =
      builder->AddTexture({name, features::AprilTagImage(marker.id, kPixelsPerBit, kBorderBits)});
  const int material = builder->AddMaterial(name, texture);
  const int bits = features::AprilTagBlackSquareBits();
  const double plate_m = marker.size_m * (bits + 2.0 * kBorderBits) / bits;
  // MakeQuad maps the image upright onto its x-y plane (u along +x, v along -y), normal +z: its
  // frame is the marker frame.
  return builder->AddMesh(name, MakeQuad({plate_m, plate_m}, UvMapping{{plate_m, plate_m}, {0, 0}}),
                          material, marker.T_world_marker);
}

}  // namespace mavis::sim
