# The active image-based modeling loop (`mavis model`, owner: nbv): capture, reconstruct,
# coverage, next-best views, repeat; the hand-designed baseline plans through the same
# reconstruction; and their run folders.
if(TARGET mavis::nbv AND TARGET mavis::recon)
  list(APPEND _pipeline_srcs active_model.cc active_model_folder.cc capture_plan_model.cc
       internal/structure_studio.cc internal/capture_reconstruction.cc)
endif()
