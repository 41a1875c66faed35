dcslam_add_library(NAME dcslam_solvers
  SRCS two_view.cc two_view_models.cc two_view_rows.cc
  DEPS dcslam_database dcslam_geometry dcslam_util Eigen3::Eigen)

dcslam_add_test(NAME solvers_two_view_test SRCS two_view_test.cc
                DEPS dcslam_solvers)
dcslam_add_test(NAME solvers_two_view_models_test SRCS two_view_models_test.cc
                DEPS dcslam_solvers)
dcslam_add_test(NAME solvers_two_view_poses_test SRCS two_view_poses_test.cc
                DEPS dcslam_solvers)
