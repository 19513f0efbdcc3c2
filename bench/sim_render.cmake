# Rendering and ray-casting speed on the built-in room scene (owner: render).
mavis_add_benchmark(sim_render
  SRCS ${CMAKE_CURRENT_LIST_DIR}/sim_render_bench.cc
  DEPS mavis::sim)
