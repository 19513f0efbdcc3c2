find_package(GTest REQUIRED)
include(GoogleTest)

add_library(mavis_test_support support/test_support.cc)
target_include_directories(mavis_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(mavis_test_support PUBLIC mavis::geometry GTest::gmock)

# One folder per module, each owning its CMakeLists.txt (mavis_add_test calls).
foreach(module base geometry cameras sensors features io sim eval vo slam fusion control recon nbv coslam pipelines
               flight apps
               e2e realdata)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
