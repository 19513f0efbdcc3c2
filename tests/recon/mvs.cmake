# recon (dense part): constrained Delaunay, plane geometry, linear MVS on a synthetic plane,
# fusion and the bad inputs of ReconstructDense.
mavis_add_test(recon_mvs_test
  SRCS ${CMAKE_CURRENT_LIST_DIR}/mvs_test.cc
  DEPS mavis::recon)
