# Tests of the TUM, KITTI, Kalibr YAML, PLY and trajectory-file formats (owner: formats).
mavis_add_test(io_formats_test
  SRCS ${CMAKE_CURRENT_LIST_DIR}/tum_trajectory_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/kitti_odometry_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/trajectory_file_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/kalibr_yaml_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/ply_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/format_mutation_test.cc
  DEPS mavis::io)
