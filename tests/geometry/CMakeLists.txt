mavis_add_test(geometry_test
  SRCS so3_test.cc se3_test.cc sim3_test.cc manifolds_test.cc
  DEPS mavis::geometry Ceres::ceres)

# Multi-view geometry and the optimisers, one owner a file.
foreach(_part two_view optimization)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${_part}.cmake OPTIONAL)
endforeach()
