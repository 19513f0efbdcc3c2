# The optimisers: pose-only, triangulation, bundle adjustment, and the sparse SfM model.
set(_optimization_tests)
foreach(_name pose_optimizer triangulation bundle_adjustment sparse_model)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_name}_test.cc)
    list(APPEND _optimization_tests ${_name}_test.cc)
  endif()
endforeach()
mavis_add_test(geometry_optimization_test
  SRCS ${_optimization_tests}
  DEPS mavis::geometry)
