dcslam_add_library(NAME dcslam_slam_map
  SRCS frame.cc keyframe.cc landmark.cc map.cc
  DEPS dcslam_features dcslam_bow dcslam_optimization dcslam_geometry
       dcslam_sensor dcslam_util Eigen3::Eigen)
