# Checks on the real datasets of ../shared/data that span several modules. They skip with a
# message when the data are absent.
mavis_add_test(realdata_euroc_test
  SRCS euroc_camera_test.cc euroc_stereo_epipolar_test.cc euroc_gyro_integration_test.cc
  DEPS mavis::io mavis::cameras mavis::geometry opencv_video opencv_imgproc
  LABELS realdata)

# Later capabilities list their own cases, one owner a file.
foreach(_part slam recon mvs fusion coslam)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${_part}.cmake OPTIONAL)
endforeach()
