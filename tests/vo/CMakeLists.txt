# Helpers shared by the vo tests, bench_vo and the figure program (no GoogleTest inside).
add_library(mavis_vo_test_scenes STATIC synthetic_floor.cc synthetic_flight.cc)
target_include_directories(mavis_vo_test_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mavis_vo_test_scenes PUBLIC mavis::vo opencv_imgproc)

mavis_add_test(vo_test
  SRCS homography_estimator_test.cc planar_translation_test.cc gyro_integrator_test.cc
       sonar_height_test.cc flow_odometry_test.cc
  DEPS mavis::vo mavis_vo_test_scenes)

# Not a test: writes the figure of docs/vo.md (vo_figure <output.png>).
add_executable(vo_figure vo_figure.cc)
target_link_libraries(vo_figure PRIVATE mavis::vo mavis_vo_test_scenes opencv_imgcodecs)
