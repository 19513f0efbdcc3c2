mavis_add_test(features_test
  SRCS image_pyramid_test.cc grid_detector_test.cc klt_tracker_test.cc feature_tracker_test.cc
       grid_detector_options_test.cc klt_gain_test.cc orb_test.cc sift_test.cc matcher_test.cc
       thumbnail_test.cc april_tag_test.cc
  DEPS mavis::features opencv_imgproc opencv_features2d opencv_calib3d)

# Two EuRoC V1_01 frames: ORB and SIFT matches checked against a fundamental matrix.
mavis_add_test(features_realdata_test
  SRCS euroc_matching_test.cc
  DEPS mavis::features opencv_imgproc opencv_imgcodecs opencv_calib3d
  LABELS realdata)
