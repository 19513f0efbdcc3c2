# vo: downward optical-flow odometry with gyro de-rotation and sonar scale (thesis ch. 3).
# An estimator: it sees measurements, never a world or a file (DESIGN.md section 1).
mavis_add_library(vo
  SRCS planar_translation.cc gyro_integrator.cc sonar_height.cc flow_odometry.cc
  DEPS mavis::base mavis::geometry mavis::cameras mavis::sensors mavis::features
       opencv_core opencv_video)
