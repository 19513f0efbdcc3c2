# mavis_add_library(name SRCS ... DEPS ...): target mavis_<name>, alias mavis::<name>.
# The DEPS lists are the architecture (DESIGN.md section 1): a new arrow is a design change.
function(mavis_add_library name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_library(mavis_${name} ${ARG_SRCS})
  add_library(mavis::${name} ALIAS mavis_${name})
  target_include_directories(mavis_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(mavis_${name} PUBLIC ${ARG_DEPS})
endfunction()

# mavis_add_test(name SRCS ... DEPS ... [LABELS ...]): one GoogleTest binary, its cases
# registered one by one with CTest so that failures name the case.
function(mavis_add_test name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SRCS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} mavis_test_support GTest::gmock_main)
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${labels}"
    DISCOVERY_TIMEOUT 60)
endfunction()
