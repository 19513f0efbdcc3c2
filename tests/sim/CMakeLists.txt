include(${CMAKE_CURRENT_SOURCE_DIR}/render_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/vehicle_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/world_tests.cmake OPTIONAL)
