mavis_add_test(cameras_test
  SRCS camera_factory_test.cc
       camera_models_test.cc
       stereo_rectification_test.cc
       undistortion_test.cc
  DEPS mavis::cameras opencv_calib3d opencv_imgproc opencv_imgcodecs opencv_video)
