mavis_add_library(eval
  SRCS
  DEPS mavis::base mavis::geometry)
