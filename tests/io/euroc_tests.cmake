# EuRoC/ASL reader, writer, checker, sensor player and the `dataset` command (owner: euroc).
mavis_add_test(io_euroc_test
  SRCS euroc_test_data.cc
       euroc_csv_test.cc
       euroc_sensor_yaml_test.cc
       euroc_dataset_test.cc
       euroc_check_test.cc
       euroc_writer_test.cc
       euroc_streams_test.cc
       sensor_player_test.cc
       euroc_fuzz_test.cc
  DEPS mavis::io opencv_imgcodecs)

# The command file is compiled into its test, so it is tested whether or not the mavis target
# is configured.
mavis_add_test(io_dataset_command_test
  SRCS euroc_test_data.cc
       dataset_command_test.cc
       ${PROJECT_SOURCE_DIR}/apps/commands/dataset_command.cc
  DEPS mavis::io opencv_imgcodecs CLI11::CLI11)
target_include_directories(io_dataset_command_test PRIVATE ${PROJECT_SOURCE_DIR}/apps)
