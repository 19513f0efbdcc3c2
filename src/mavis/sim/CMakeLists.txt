# The sim sources are listed in one file per group, each with one owner:
# render_sources.cmake (scenes, textures, renderer, ray casting) and
# vehicle_sources.cmake (vehicles, sensor models, trajectories).
set(MAVIS_SIM_RENDER_SRCS)
set(MAVIS_SIM_RENDER_DEPS)
set(MAVIS_SIM_VEHICLE_SRCS)
set(MAVIS_SIM_WORLD_SRCS)
include(${CMAKE_CURRENT_SOURCE_DIR}/render_sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/vehicle_sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/world_sources.cmake OPTIONAL)

mavis_add_library(sim
  SRCS scene.cc ${MAVIS_SIM_RENDER_SRCS} ${MAVIS_SIM_VEHICLE_SRCS} ${MAVIS_SIM_WORLD_SRCS}
  DEPS mavis::base mavis::geometry mavis::cameras mavis::sensors mavis::features
       opencv_core opencv_imgproc ${MAVIS_SIM_RENDER_DEPS})
