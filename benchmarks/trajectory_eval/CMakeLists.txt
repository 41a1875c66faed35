dcslam_add_library(NAME dcslam_trajectory_eval
  SRCS trajectory_eval.cc
  DEPS dcslam_geometry dcslam_dataset dcslam_util)

dcslam_add_test(NAME trajectory_eval_test SRCS trajectory_eval_test.cc
  DEPS dcslam_trajectory_eval)
