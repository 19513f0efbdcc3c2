# pipelines: closed loops and batch runs that wire a source (World or dataset) to estimators and
# controllers. The only library (with apps) that knows both the sources and the estimators.
# Sources are added as they exist (sim export: sim_export*; flights: fly*, vo_run*, run_folder*).
set(_pipeline_srcs)
foreach(_src sim_export.cc progress_bar.cc run_folder.cc vo_flight.cc vo_flight_scenario.cc
             vo_dataset_run.cc flight_metrics.cc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_src})
    list(APPEND _pipeline_srcs ${_src})
  endif()
endforeach()
# Each later pipeline lists its own sources (slam runs, reconstruction runs), one owner a file.
foreach(_part slam recon drone_flight active_model follow plan_flight coslam_map coslam_dataset)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${_part}_sources.cmake OPTIONAL)
endforeach()
set(_pipeline_deps mavis::base mavis::geometry mavis::sensors mavis::io mavis::sim mavis::eval yaml-cpp
    nlohmann_json::nlohmann_json)
foreach(_module vo slam fusion control recon nbv coslam)
  if(TARGET mavis::${_module})
    list(APPEND _pipeline_deps mavis::${_module})
  endif()
endforeach()
if(_pipeline_srcs)
  mavis_add_library(pipelines SRCS ${_pipeline_srcs} DEPS ${_pipeline_deps})
endif()
