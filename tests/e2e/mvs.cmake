# Dense reconstruction end to end: a short structure-scene export with ground-truth poses ->
# linear MVS -> fusion -> Poisson -> accuracy/completeness against the ground-truth mesh.
if(TARGET mavis::pipelines AND TARGET mavis::recon)
  mavis_add_test(mvs_e2e_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/mvs_e2e_test.cc
    DEPS mavis::pipelines mavis::recon mavis::eval mavis::io opencv_imgcodecs
    LABELS e2e)
endif()
