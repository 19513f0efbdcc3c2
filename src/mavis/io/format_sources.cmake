# Sources of the TUM, KITTI, Kalibr YAML, PLY, COLMAP and trajectory-file formats (owner: formats).
set(MAVIS_IO_FORMAT_SRCS
  colmap_text_model.cc
  internal/ply_header.cc
  internal/rotation_checks.cc
  internal/text_file.cc
  kalibr_yaml.cc
  kitti_odometry.cc
  ply.cc
  ply_writer.cc
  trajectory_file.cc
  tum_trajectory.cc)
