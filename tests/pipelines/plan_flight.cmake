# FlyPlan, the simulated Bebop 2 flying a capture plan on its estimate (owner: plan flight). No
# scenario, no rendering.
if(TARGET mavis::pipelines AND TARGET mavis::fusion AND TARGET mavis::control)
  mavis_add_test(pipelines_plan_flight_test
    SRCS plan_flight_test.cc
    DEPS mavis::pipelines)
endif()
