# recon: image-based modeling. Sparse reconstruction (SIFT features, pair matching with geometric
# verification, incremental and known-pose structure from motion) and the fast linear mesh MVS.
#
# Contract with the dense part: mvs_sources.cmake (optional, next to this file) appends its
# sources to `_recon_srcs` (paths relative to this folder) and the libraries it needs (CGAL,
# Open3D, ...) to `_recon_deps`; it may also find_package what it needs. It must not reset
# either list.
set(_recon_srcs
  feature_database.cc
  pair_matching.cc
  track_builder.cc
  incremental_sfm.cc
  sfm_problem.cc
  internal/sfm_mapper.cc
  internal/sfm_mapper_active_search.cc
  internal/model_merge.cc
  sfm_evaluation.cc)
set(_recon_deps mavis::base mavis::geometry mavis::cameras opencv_core opencv_imgproc
    opencv_features2d opencv_calib3d)
if(TARGET mavis::features)
  list(APPEND _recon_deps mavis::features)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/mvs_sources.cmake OPTIONAL)
mavis_add_library(recon
  SRCS ${_recon_srcs}
  DEPS ${_recon_deps})
# Consumers (pipelines, apps) call the dense stage only when it is built.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mvs_sources.cmake)
  target_compile_definitions(mavis_recon PUBLIC MAVIS_RECON_DENSE=1)
endif()
