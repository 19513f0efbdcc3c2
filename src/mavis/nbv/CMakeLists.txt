# nbv: coverage evaluation of a reconstructed model, plane-by-plane next-best-view planning and
# the hand-designed capture plans of the thesis (chapter 6). Ray queries run on Embree against
# the reconstructed mesh itself: nbv never sees the simulator's world.
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)

mavis_add_library(nbv
  SRCS camera_view.cc
       mesh_ray_caster.cc
       face_geometry.cc
       coverage.cc
       coverage_confidence.cc
       height_map.cc
       surface_patches.cc
       candidate_views.cc
       view_selection.cc
       tour.cc
       nbv_planner.cc
       baseline_plans.cc
  DEPS mavis::base mavis::geometry mavis::recon embree Threads::Threads)
