# Collaborative SLAM on recorded multi-camera EuRoC/ASL datasets (mavis coslam DATASET): reads
# the cameras through the slam runs' dataset reader, so it needs the coslam and slam modules.
# MAVIS_PIPELINES_COSLAM_DATASET tells the command (apps/commands/coslam_command.cc) it is there.
if(TARGET mavis::coslam AND TARGET mavis::slam)
  list(APPEND _pipeline_srcs coslam_dataset.cc coslam_dataset_run_folder.cc marker_file.cc)
  cmake_language(DEFER CALL target_compile_definitions mavis_pipelines PUBLIC
                 MAVIS_PIPELINES_COSLAM_DATASET)
endif()
