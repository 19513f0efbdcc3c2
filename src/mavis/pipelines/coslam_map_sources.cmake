# The CoSLAM map as a coloured PLY, shared by the follow loop and the dataset runs.
if(TARGET mavis::coslam)
  list(APPEND _pipeline_srcs coslam_map_ply.cc)
endif()
