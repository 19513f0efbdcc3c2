# Tests of scenes, textures, rendering and ray casting (owner: render).
add_library(mavis_sim_render_test_util STATIC ${CMAKE_CURRENT_LIST_DIR}/render_test_util.cc)
target_include_directories(mavis_sim_render_test_util PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(mavis_sim_render_test_util PUBLIC mavis::sim GTest::gtest)

mavis_add_test(sim_scene_test
  SRCS ${CMAKE_CURRENT_LIST_DIR}/procedural_texture_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/scene_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/embree_ray_caster_test.cc
  DEPS mavis::sim opencv_imgcodecs)
mavis_add_test(sim_render_test
  SRCS ${CMAKE_CURRENT_LIST_DIR}/gl_renderer_test.cc
  DEPS mavis::sim mavis_sim_render_test_util)

# Not a test: writes the figures of docs/sim_scenes.md (sim_render_figures docs/figures).
add_executable(sim_render_figures ${CMAKE_CURRENT_LIST_DIR}/sim_render_figures.cc)
target_link_libraries(sim_render_figures PRIVATE mavis::sim opencv_imgcodecs)
