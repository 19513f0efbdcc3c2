# Like src/mavis/io: one list of test binaries per group, each file with one owner.
include(${CMAKE_CURRENT_SOURCE_DIR}/euroc_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/format_tests.cmake OPTIONAL)
