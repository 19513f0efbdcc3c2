# Collaborative SLAM on rendered images (owner: coslam): two cameras orbit the arena's moving
# target; per-camera ATE and the target position error. Skips without OpenGL.
if(TARGET mavis::coslam AND TARGET mavis::sim)
  mavis_add_test(e2e_coslam_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/coslam_e2e_test.cc
    DEPS mavis::coslam mavis::sim
    LABELS e2e)
endif()
# The target-following loop (owner: follow): two robots orbit the arena's target on CoSLAM
# estimates (scenarios/arena_orbit.yaml, 30 s), and a stopped camera; labelled e2e.
if(TARGET mavis::pipelines AND TARGET mavis::coslam AND TARGET mavis::control)
  mavis_add_test(e2e_follow_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/follow_e2e_test.cc
    DEPS mavis::pipelines
    LABELS e2e)
  target_compile_definitions(e2e_follow_test PRIVATE MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# Camera groups split and merge on rendered images (owner: coslam): two cameras drive apart
# around the arena and meet again; the split, the merge, the fused duplicates and the ATE with
# and without the map merge. Skips without OpenGL.
if(TARGET mavis::coslam AND TARGET mavis::sim)
  mavis_add_test(e2e_coslam_groups_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/coslam_groups_e2e_test.cc
    DEPS mavis::coslam mavis::sim
    LABELS e2e)
endif()
# The metric world frame from AprilTag markers on rendered images (owner: coslam): two cameras
# without start poses map the arena up to scale; three markers on the south wall give
# S_world_map. Skips without OpenGL.
if(TARGET mavis::coslam AND TARGET mavis::sim)
  mavis_add_test(e2e_coslam_markers_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/coslam_markers_e2e_test.cc
    DEPS mavis::coslam mavis::sim opencv_imgcodecs opencv_imgproc
    LABELS e2e)
endif()
