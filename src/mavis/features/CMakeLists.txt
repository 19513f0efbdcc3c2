mavis_add_library(features
  SRCS image_pyramid.cc grid_detector.cc klt_tracker.cc feature_tracker.cc orb.cc sift.cc
       matcher.cc thumbnail.cc april_tag.cc
  DEPS mavis::base mavis::cameras opencv_core opencv_imgproc opencv_video opencv_features2d
       apriltag::apriltag apriltag::apriltag-utils)
