mavis_add_test(features_test
  SRCS image_pyramid_test.cc
  DEPS mavis::features opencv_imgproc)
