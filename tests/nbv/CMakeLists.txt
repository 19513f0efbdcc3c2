# nbv: coverage, greedy selection, tours, the planner and the baseline plans.
mavis_add_test(nbv_test
  SRCS coverage_test.cc view_selection_test.cc tour_test.cc nbv_planner_test.cc
       baseline_plans_test.cc
  DEPS mavis::nbv)
