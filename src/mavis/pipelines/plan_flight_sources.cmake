# A simulated Bebop 2 flying a capture plan on its onboard estimate (pipelines/plan_flight.h,
# the flight of the active modeling loop). Needs the fusion and control modules.
if(TARGET mavis::fusion AND TARGET mavis::control)
  list(APPEND _pipeline_srcs plan_flight.cc)
endif()
