# The ch. 3 closed loop (pipelines/vo_flight*, flight_metrics, run_folder, vo_dataset_run):
# unit tests, the closed-loop scenario tests (label e2e) and the altitude/texture sweep tool
# behind docs/vo_flight.md.
if(TARGET mavis::pipelines AND TARGET mavis::vo AND TARGET mavis::fusion AND TARGET mavis::control)
  mavis_add_test(flight_unit_test
    SRCS vo_flight_scenario_test.cc flow_navigator_test.cc flight_metrics_test.cc
    DEPS mavis::pipelines mavis::cameras)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/vo_flight_e2e_test.cc)
    mavis_add_test(flight_e2e_test
      SRCS vo_flight_e2e_test.cc
      DEPS mavis::pipelines
      LABELS e2e)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/flight_sweep.cc)
    # Not a test: `flight_sweep OUT_DIR` flies the sweeps and writes CSV for scripts/plot_flight.py.
    add_executable(flight_sweep flight_sweep.cc)
    target_link_libraries(flight_sweep PRIVATE mavis::pipelines)
  endif()
endif()
