# The monocular SLAM on short simulated room flights (owner: slam runs), labelled e2e.
if(TARGET mavis::slam AND TARGET mavis::pipelines)
  mavis_add_test(e2e_slam_test
    SRCS slam_e2e_test.cc
    DEPS mavis::pipelines
    LABELS e2e)
endif()
