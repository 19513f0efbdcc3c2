# Two-view and absolute-pose geometry: RANSAC, essential, homography, model selection, PnP.
mavis_add_test(geometry_two_view_test
  SRCS ${CMAKE_CURRENT_LIST_DIR}/ransac_test.cc ${CMAKE_CURRENT_LIST_DIR}/essential_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/homography_test.cc
       ${CMAKE_CURRENT_LIST_DIR}/two_view_geometry_test.cc ${CMAKE_CURRENT_LIST_DIR}/pnp_test.cc
  DEPS mavis::geometry)
