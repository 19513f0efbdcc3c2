# The background bundle adjustment and the front end's speed work of CoSlamSystem.
mavis_add_test(coslam_speed_test
  SRCS co_slam_speed_test.cc
  DEPS mavis::coslam mavis::cameras mavis::geometry)
