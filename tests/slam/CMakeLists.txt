mavis_add_test(slam_test
  SRCS synthetic_room.cc slam_options_test.cc keyframe_policy_test.cc map_io_test.cc
       slam_system_test.cc point_refinder_test.cc
       rotation_aligner_test.cc
  DEPS mavis::slam mavis::geometry mavis::cameras opencv_imgproc)
