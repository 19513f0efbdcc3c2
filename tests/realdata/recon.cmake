# Structure from motion on the real MVS datasets (owner: recon): Strecha fountain-P11 against
# its LIDAR-registered cameras, the Middlebury rings against their calibration.
if(TARGET mavis::pipelines AND TARGET mavis::recon)
  mavis_add_test(realdata_recon_test
    SRCS recon_sfm_realdata_test.cc
    DEPS mavis::pipelines
    LABELS realdata)
endif()
