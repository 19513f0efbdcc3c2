# The active image-based modeling loop (`mavis model`, owner: nbv): capture, reconstruct,
# coverage, next-best views, repeat; and its run folder.
if(TARGET mavis::nbv AND TARGET mavis::recon)
  list(APPEND _pipeline_srcs active_model.cc active_model_folder.cc)
endif()
