# The mavis CLI. CLI11 and nlohmann-json are slow to compile: keep them in these files only.
add_executable(mavis
  main.cc
  commands/dataset_command.cc
  commands/eval_command.cc
  commands/eval_report.cc
  commands/demo_command.cc
  commands/calib_command.cc
  commands/bench_command.cc)
target_include_directories(mavis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mavis PRIVATE mavis::io mavis::eval CLI11::CLI11 nlohmann_json::nlohmann_json)
# Lets the CLI find scripts/ (plotting) and scenarios/ when run from a build tree.
target_compile_definitions(mavis PRIVATE MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The commands that run pipelines (sim, fly, vo), each added with MAVIS_COMMAND_<NAME> so that
# main.cc registers exactly the commands that are built.
if(TARGET mavis::pipelines)
  target_link_libraries(mavis PRIVATE mavis::pipelines)
  foreach(command sim fly vo slam recon fuse model follow coslam)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/commands/${command}_command.cc)
      target_sources(mavis PRIVATE commands/${command}_command.cc)
      string(TOUPPER ${command} _upper)
      target_compile_definitions(mavis PRIVATE MAVIS_COMMAND_${_upper})
    endif()
  endforeach()
endif()
