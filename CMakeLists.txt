cmake_minimum_required(VERSION 3.25)
project(mavis VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(MAVIS_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on in CI)" OFF)
option(MAVIS_BUILD_TESTS "Build the unit and scenario tests" ON)
option(MAVIS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# The 75 test and benchmark programs each carry the full debug info of the libraries they link
# (about 100 MB apiece, 11 GB per build tree). Compressing it at link time and keeping the static
# libraries thin (they reference the objects instead of copying them) cuts the tree by roughly
# two thirds without touching compile flags, so ccache keeps hitting and gdb still reads it.
include(CheckLinkerFlag)
check_linker_flag(CXX "-Wl,--compress-debug-sections=zlib" MAVIS_LINKER_COMPRESSES_DEBUG)
if(MAVIS_LINKER_COMPRESSES_DEBUG)
  add_link_options("-Wl,--compress-debug-sections=zlib")
endif()
set(CMAKE_CXX_ARCHIVE_CREATE "<CMAKE_AR> qcT <TARGET> <LINK_FLAGS> <OBJECTS>")
set(CMAKE_CXX_ARCHIVE_APPEND "<CMAKE_AR> qT <TARGET> <LINK_FLAGS> <OBJECTS>")

add_compile_options(-Wall -Wextra -Wpedantic)
if(MAVIS_WARNINGS_AS_ERRORS)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d video)
find_package(Ceres 2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(apriltag REQUIRED)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(MavisHelpers)

add_subdirectory(src/mavis/base)
add_subdirectory(src/mavis/geometry)
add_subdirectory(src/mavis/cameras)
add_subdirectory(src/mavis/sensors)
if(EXISTS ${PROJECT_SOURCE_DIR}/src/mavis/features/CMakeLists.txt)
  add_subdirectory(src/mavis/features)
endif()
add_subdirectory(src/mavis/io)
if(EXISTS ${PROJECT_SOURCE_DIR}/src/mavis/sim/render_sources.cmake)
  add_subdirectory(src/mavis/sim)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/src/mavis/eval/CMakeLists.txt)
  add_subdirectory(src/mavis/eval)
endif()
# The estimator group (DESIGN.md section 1) and the pipelines that wire it to sources.
foreach(module vo slam fusion control recon nbv coslam pipelines)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/mavis/${module}/CMakeLists.txt)
    add_subdirectory(src/mavis/${module})
  endif()
endforeach()
if(EXISTS ${PROJECT_SOURCE_DIR}/apps/commands/eval_command.cc AND
   EXISTS ${PROJECT_SOURCE_DIR}/apps/commands/dataset_command.cc AND
   EXISTS ${PROJECT_SOURCE_DIR}/apps/commands/demo_command.cc)
  add_subdirectory(apps)
endif()

if(MAVIS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MAVIS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
