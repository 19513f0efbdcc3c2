mavis_add_test(base_test
  SRCS errors_test.cc rng_test.cc timestamp_test.cc
  DEPS mavis::base)
