mavis_add_test(fusion_test
  SRCS chi_square_test.cc axis_kalman_filter_test.cc axis_kalman_consistency_test.cc
       flow_kalman_filter_test.cc attitude_filter_test.cc
       consistency_test.cc drone_ekf_test.cc scale_estimator_test.cc scale_filter_test.cc
  DEPS mavis::fusion)
target_include_directories(fusion_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
