# recon (SfM part): matching and verification, tracks, incremental and known-pose SfM on a
# synthetic scene, COLMAP text model round trip, and the bad inputs of `mavis recon`.
add_library(mavis_recon_test_scene STATIC synthetic_scene.cc)
target_include_directories(mavis_recon_test_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mavis_recon_test_scene PUBLIC mavis::recon)

mavis_add_test(recon_sfm_test
  SRCS pair_matching_test.cc track_builder_test.cc incremental_sfm_test.cc
       known_pose_sfm_test.cc
  DEPS mavis_recon_test_scene mavis::recon)

mavis_add_test(recon_colmap_io_test
  SRCS colmap_text_model_test.cc
  DEPS mavis_recon_test_scene mavis::io)

if(TARGET mavis::pipelines)
  mavis_add_test(recon_input_test
    SRCS recon_bad_input_test.cc
    DEPS mavis::pipelines opencv_imgcodecs)
endif()

# The dense stage lists its own tests.
include(${CMAKE_CURRENT_SOURCE_DIR}/mvs.cmake OPTIONAL)
