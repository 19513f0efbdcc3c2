# The world clock and scenarios (owners: world.cc — world; scenario*.cc — scenarios).
# Included by CMakeLists.txt; files are added as they exist.
set(MAVIS_SIM_WORLD_SRCS)
foreach(_src world.cc camera_mount.cc scenario.cc scenario_yaml.cc scenario_trajectory_yaml.cc
             scenario_sensor_yaml.cc)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/${_src})
    list(APPEND MAVIS_SIM_WORLD_SRCS ${_src})
  endif()
endforeach()
