# Sources of the reconstruction runs (`mavis recon`, owner: recon): input discovery, the run and
# its folder.
if(TARGET mavis::recon)
  list(APPEND _pipeline_srcs recon_input.cc recon_run.cc)
endif()
