# Vehicle, sensor-model and trajectory tests (owner: vehicles). Included by CMakeLists.txt.
if(TARGET mavis::sim)
  set(_vehicle_test_dir ${CMAKE_CURRENT_LIST_DIR})
  mavis_add_test(sim_vehicles_test
    SRCS ${_vehicle_test_dir}/quadrotor_test.cc
         ${_vehicle_test_dir}/trajectory_test.cc
         ${_vehicle_test_dir}/imu_model_test.cc
         ${_vehicle_test_dir}/sensor_models_test.cc
         ${_vehicle_test_dir}/ground_vehicles_test.cc
         ${_vehicle_test_dir}/vehicle_test_util.cc
    DEPS mavis::sim)
  # Writes the data of docs/figures/sim_vehicles.png (plotted by plot_sim_vehicles.py).
  add_executable(sim_vehicles_figure_data
    ${_vehicle_test_dir}/sim_vehicles_figure_data.cc ${_vehicle_test_dir}/vehicle_test_util.cc)
  target_link_libraries(sim_vehicles_figure_data PRIVATE mavis::sim)
  target_include_directories(sim_vehicles_figure_data PRIVATE ${_vehicle_test_dir})
endif()
