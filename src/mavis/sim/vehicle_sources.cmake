# Vehicles, sensor models and trajectories (owner: vehicles). Included by CMakeLists.txt.
set(MAVIS_SIM_VEHICLE_SRCS
  altimeter.cc
  flatness.cc
  flight_controller.cc
  ground_robot.cc
  ground_truth_sampler.cc
  imu_model.cc
  kinematic_state.cc
  min_snap.cc
  moving_target.cc
  navdata_model.cc
  quadrotor.cc
  quadrotor_params.cc
  range_sensor.cc
  rotor_mixer.cc
  trajectory_generators.cc
)
