# DroneEkf open-loop on the EuRoC V1_01 IMU log with ground-truth-derived navdata and "SLAM".
if(TARGET mavis::fusion AND TARGET mavis::io)
  mavis_add_test(realdata_fusion_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/fusion_euroc_test.cc
    DEPS mavis::fusion mavis::io
    LABELS realdata)
endif()
