# `mavis coslam DATASET` (owner: coslam dataset runs): synchronisation, camera list and bad input
# on tiny written datasets, with the command file compiled in; and the EuRoC V1_01 micro stereo
# pair as two cameras mapping together (skips without the shared data), labelled realdata.
if(TARGET mavis::pipelines AND TARGET mavis::coslam AND TARGET mavis::slam)
  mavis_add_test(pipelines_coslam_dataset_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/coslam_dataset_test.cc ${CMAKE_CURRENT_LIST_DIR}/marker_file_test.cc
         ${PROJECT_SOURCE_DIR}/apps/commands/coslam_command.cc
         ${PROJECT_SOURCE_DIR}/apps/commands/eval_report.cc
    DEPS mavis::pipelines CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgcodecs)
  target_include_directories(pipelines_coslam_dataset_test PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  mavis_add_test(realdata_coslam_dataset_euroc_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/coslam_dataset_euroc_test.cc
    DEPS mavis::pipelines
    LABELS realdata)
endif()
