dcslam_add_library(NAME dcslam_geometry
  SRCS alignment.cc geometry_json.cc rigid3.cc trajectory.cc
  DEPS dcslam_util Eigen3::Eigen)

dcslam_add_test(NAME geometry_rigid3_test SRCS rigid3_test.cc
                DEPS dcslam_geometry)
dcslam_add_test(NAME geometry_alignment_test SRCS alignment_test.cc
                DEPS dcslam_geometry)
dcslam_add_test(NAME geometry_trajectory_test SRCS trajectory_test.cc
                DEPS dcslam_geometry Ceres::ceres)
dcslam_add_test(NAME geometry_json_test SRCS geometry_json_test.cc
                DEPS dcslam_geometry)
