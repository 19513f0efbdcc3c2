# slam: monocular keyframe SLAM (thesis ch.4): KLT tracking against a keyframe map, local
# bundle adjustment in a mapping thread, relocalisation, map files. An estimator: it sees
# images and times, never a world or a dataset (DESIGN.md section 1).
find_package(Threads REQUIRED)
mavis_add_library(slam
  SRCS slam_options.cc map.cc map_io.cc slam_system.cc slam_initialisation.cc slam_tracking.cc
       slam_relocalisation.cc internal/track_set.cc internal/rotation_aligner.cc
       internal/image_descriptors.cc internal/initializer.cc internal/keyframe_policy.cc
       internal/local_mapper.cc internal/point_refinder.cc internal/relocalizer.cc
  DEPS mavis::base mavis::geometry mavis::cameras mavis::features opencv_core opencv_imgproc
       opencv_features2d opencv_video Threads::Threads)
