# Scenario tests: short simulated runs end to end, labelled e2e (ctest -L e2e).
if(TARGET mavis::pipelines)
  mavis_add_test(e2e_sim_export_test
    SRCS sim_export_e2e_test.cc
    DEPS mavis::pipelines mavis::features
    LABELS e2e)
endif()

# Later capabilities list their own cases, one owner a file.
foreach(_part slam recon mvs drone_flight nbv coslam coslam_dataset)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${_part}.cmake OPTIONAL)
endforeach()
