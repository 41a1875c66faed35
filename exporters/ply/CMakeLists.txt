dcslam_add_library(NAME dcslam_ply SRCS ply.cc ply_header.cc ply_read.cc
                   DEPS Eigen3::Eigen dcslam_util)
dcslam_add_test(NAME ply_test SRCS ply_test.cc DEPS dcslam_ply)
