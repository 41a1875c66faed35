# Documentation camera: trajectory-guided monocular SLAM into fragments.
dcslam_add_library(NAME dcslam_documentation
  SRCS doc_frame_builder.cc trajectory_prior.cc
  DEPS dcslam_slam_map dcslam_geometry dcslam_features dcslam_util ${OpenCV_LIBS})

dcslam_add_test(NAME documentation_doc_frame_builder_test
                SRCS doc_frame_builder_test.cc DEPS dcslam_documentation)
dcslam_add_test(NAME documentation_trajectory_prior_test
                SRCS trajectory_prior_test.cc DEPS dcslam_documentation)
