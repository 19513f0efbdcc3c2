# World and scenario tests. Included by CMakeLists.txt; each test file is added as it exists.
if(TARGET mavis::sim)
  foreach(_name world scenario)
    if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${_name}_test.cc)
      mavis_add_test(sim_${_name}_test SRCS ${CMAKE_CURRENT_LIST_DIR}/${_name}_test.cc
                     DEPS mavis::sim)
    endif()
  endforeach()
endif()
