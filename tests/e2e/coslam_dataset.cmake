# Collaborative against single-camera SLAM on one recorded flight (owner: coslam dataset runs):
# scenarios/arena_pair_{static,dynamic}.yaml exported, then `coslam` on both cameras and `slam`
# on each; per-robot ATE compared. Skips without OpenGL. Labelled e2e.
if(TARGET mavis::pipelines AND TARGET mavis::coslam AND TARGET mavis::slam)
  mavis_add_test(e2e_coslam_dataset_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/coslam_dataset_e2e_test.cc
    DEPS mavis::pipelines
    LABELS e2e)
  target_compile_definitions(e2e_coslam_dataset_test PRIVATE
                             MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
