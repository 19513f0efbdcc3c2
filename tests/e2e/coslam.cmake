# Collaborative SLAM on rendered images (owner: coslam): two cameras orbit the arena's moving
# target; per-camera ATE and the target position error. Skips without OpenGL.
if(TARGET mavis::coslam AND TARGET mavis::sim)
  mavis_add_test(e2e_coslam_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/coslam_e2e_test.cc
    DEPS mavis::coslam mavis::sim
    LABELS e2e)
endif()
