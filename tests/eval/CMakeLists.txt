mavis_add_test(eval_test
  SRCS umeyama_test.cc association_test.cc trajectory_alignment_test.cc error_statistics_test.cc
       ate_test.cc rpe_test.cc model_accuracy_test.cc observable_surface_test.cc
  DEPS mavis::eval mavis::io)

# Real files of ../shared/data against crosscheck_eval.py (numpy); skips without python3/numpy.
mavis_add_test(eval_crosscheck_test
  SRCS eval_crosscheck_test.cc
  DEPS mavis::eval mavis::io nlohmann_json::nlohmann_json
  LABELS realdata)
