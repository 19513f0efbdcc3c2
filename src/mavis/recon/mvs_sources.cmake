# Linear triangle-mesh multi-view stereo, depth fusion and Poisson surface (docs/mvs.md).
find_package(CGAL REQUIRED)
find_package(Open3D REQUIRED)
# mavis_recon links them publicly, so every target that links it must see them.
foreach(_target CGAL::CGAL Open3D::Open3D)
  get_target_property(_global ${_target} IMPORTED_GLOBAL)
  if(NOT _global)
    set_target_properties(${_target} PROPERTIES IMPORTED_GLOBAL TRUE)
  endif()
endforeach()
list(APPEND _recon_srcs
  ${CMAKE_CURRENT_LIST_DIR}/edge_extraction.cc
  ${CMAKE_CURRENT_LIST_DIR}/constrained_delaunay.cc
  ${CMAKE_CURRENT_LIST_DIR}/plane_homography.cc
  ${CMAKE_CURRENT_LIST_DIR}/inverse_depth_mesh.cc
  ${CMAKE_CURRENT_LIST_DIR}/linear_mvs.cc
  ${CMAKE_CURRENT_LIST_DIR}/depth_maps.cc
  ${CMAKE_CURRENT_LIST_DIR}/depth_fusion.cc
  ${CMAKE_CURRENT_LIST_DIR}/poisson_surface.cc
  ${CMAKE_CURRENT_LIST_DIR}/dense_reconstruction.cc)
list(APPEND _recon_deps CGAL::CGAL Open3D::Open3D opencv_imgproc opencv_calib3d)
