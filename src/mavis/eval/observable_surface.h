#pragma once

// The part of a ground-truth surface that a camera could see at all. A simulated object's mesh
// has faces no viewpoint reaches: the bottom of a box standing on the ground, the top of the
// walls under a closed roof, the inner side of a roof slab, a post's top under its crossbar.
// Completeness measured against those faces has a ceiling far below 100 % whatever the
// capture; real ground truth (a laser scan) never contains them. This keeps the faces that
// touch the free space connected to the sky:
//   1. the target is split until no edge is longer than max_edge_m, so that a face is either
//      outside or inside (a roof slab's underside is outside only along its overhang);
//   2. the scene (target and everything around it, ground included) is rasterised into voxels
//      of voxel_m, grown by one voxel so that seams between meshes do not leak;
//   3. the free voxels reached from the top of the grid (the sky) by 6-connected flood fill are
//      the exterior;
//   4. a face is observable when a probe point probe_distance_m from its centroid, along either
//      side of its normal or 45 degrees off it, lies in the exterior and the segment to it
//      crosses no other surface (so the rim of a box's bottom does not see out through the
//      box's own walls).
// Cameras fly in the exterior, so a face it does not touch cannot be seen from any of them.

#include "mavis/geometry/triangle_mesh.h"

namespace mavis::eval {

struct ObservableSurfaceOptions {
  double voxel_m = 0.05;
  double margin_m = 1.5;          // free space kept around the target's bounding box
  double max_edge_m = 0.25;       // target faces are split until no edge is longer
  double probe_distance_m = 0.3;  // beyond the grown surface voxels (about 2 voxels deep)
  void Check() const;
};

struct ObservableSurface {
  TriangleMesh mesh;  // the observable faces of the split target
  double target_area_m2 = 0.0;
  double observable_area_m2 = 0.0;
  double observable_fraction() const {
    return target_area_m2 > 0.0 ? observable_area_m2 / target_area_m2 : 0.0;
  }
};

// scene: every surface that can hide the target (it should include the target and the ground);
// faces of it outside the target's grown box are ignored. Throws InvalidOptions for bad options;
// a target without faces is a MAVIS_CHECK failure.
ObservableSurface ExtractObservableSurface(const TriangleMesh& target, const TriangleMesh& scene,
                                           const ObservableSurfaceOptions& options = {});

// Splits every triangle at the midpoint of its longest edge until no edge exceeds max_edge_m.
TriangleMesh SplitLongEdges(const TriangleMesh& mesh, double max_edge_m);

}  // namespace mavis::eval
