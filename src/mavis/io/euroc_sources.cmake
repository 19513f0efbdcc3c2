# EuRoC/ASL reader and writer, dataset checker and description, sensor player (owner: euroc).
set(MAVIS_IO_EUROC_SRCS
  dataset_issue.cc
  euroc_check.cc
  euroc_csv.cc
  euroc_dataset.cc
  euroc_depth.cc
  euroc_describe.cc
  euroc_sensor_yaml.cc
  euroc_writer.cc
  sensor_player.cc)
