# The monocular SLAM on the shared real sequences (owner: slam runs): KITTI 07 (160 frames of a
# car camera) and the nearly static EuRoC V1_01 micro sample. Skips without the data.
if(TARGET mavis::slam AND TARGET mavis::pipelines)
  mavis_add_test(realdata_slam_test
    SRCS slam_realdata_test.cc
    DEPS mavis::pipelines
    LABELS realdata)
endif()
