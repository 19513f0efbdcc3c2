# Like src/mavis/io: one list of test binaries per group, each file with one owner.
include(${CMAKE_CURRENT_SOURCE_DIR}/euroc_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/format_tests.cmake OPTIONAL)

mavis_add_test(io_field_reader_test SRCS field_reader_test.cc DEPS mavis::io)
