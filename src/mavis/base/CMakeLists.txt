mavis_add_library(base
  SRCS errors.cc logging.cc rng.cc timestamp.cc
  DEPS Eigen3::Eigen fmt::fmt spdlog::spdlog)
