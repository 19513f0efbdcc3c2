# Active image-based modeling end to end (owner: nbv): a cut-down structure-scene loop, one plan
# flown, coverage and completeness must rise.
if(TARGET mavis::pipelines AND TARGET mavis::nbv)
  mavis_add_test(nbv_active_e2e_test
    SRCS ${CMAKE_CURRENT_LIST_DIR}/nbv_active_e2e_test.cc
    DEPS mavis::pipelines
    LABELS e2e)
endif()
