# geometry: Lie groups, alignment, point clouds and meshes; multi-view geometry (RANSAC, two-view
# models, PnP, triangulation) and the optimisers (pose-only, bundle adjustment on Ceres).
set(_geometry_srcs so3.cc se3.cc sim3.cc manifolds.cc umeyama.cc point_cloud.cc triangle_mesh.cc)
foreach(_src ransac.cc essential.cc homography.cc two_view_geometry.cc pnp.cc triangulation.cc
             pose_optimizer.cc bundle_adjustment.cc sparse_model.cc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_src})
    list(APPEND _geometry_srcs ${_src})
  endif()
endforeach()
mavis_add_library(geometry
  SRCS ${_geometry_srcs}
  DEPS mavis::base Eigen3::Eigen Ceres::ceres)
