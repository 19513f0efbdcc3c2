mavis_add_test(features_test
  SRCS image_pyramid_test.cc grid_detector_test.cc klt_tracker_test.cc feature_tracker_test.cc
  DEPS mavis::features opencv_imgproc)
