mavis_add_library(fusion
  SRCS attitude_filter.cc axis_kalman_filter.cc chi_square.cc flow_kalman_filter.cc
       consistency.cc drone_model.cc drone_ekf.cc drone_ekf_delay.cc drone_ekf_measurements.cc
       drone_ekf_prediction.cc internal/drone_ekf_updates.cc scale_estimator.cc scale_filter.cc
  DEPS mavis::base mavis::geometry mavis::sensors)
