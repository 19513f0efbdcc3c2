find_package(benchmark REQUIRED)

# mavis_add_benchmark(name SRCS ... DEPS ...): a Google Benchmark program bench_<name>.
function(mavis_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_executable(bench_${name} ${ARG_SRCS})
  target_link_libraries(bench_${name} PRIVATE ${ARG_DEPS} benchmark::benchmark_main)
endfunction()

# One file per bench group (bench/<group>.cmake), each with one owner.
foreach(group geometry cameras io_euroc io_formats eval sim_render sim_vehicles sim_world
              geometry_two_view geometry_optimization features vo slam fusion control recon mvs
              nbv coslam drone_flight pipelines flight plan_flight)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${group}.cmake OPTIONAL)
endforeach()
