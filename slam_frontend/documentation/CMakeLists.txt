# Documentation camera: trajectory-guided monocular SLAM into fragments.
dcslam_add_library(NAME dcslam_documentation
  SRCS doc_frame_builder.cc trajectory_prior.cc doc_init_matching.cc
       doc_tracker.cc doc_tracker_init.cc documentation_mapper.cc
       documentation_output.cc documentation_stage.cc
  DEPS dcslam_localization dcslam_solvers dcslam_database
       dcslam_reconstruction dcslam_workspace dcslam_dataset dcslam_slam_map dcslam_geometry dcslam_features dcslam_util ${OpenCV_LIBS})

dcslam_add_test(NAME documentation_doc_frame_builder_test
                SRCS doc_frame_builder_test.cc DEPS dcslam_documentation)
dcslam_add_test(NAME documentation_trajectory_prior_test
                SRCS trajectory_prior_test.cc DEPS dcslam_documentation)
dcslam_add_test(NAME documentation_output_test
                SRCS documentation_output_test.cc DEPS dcslam_documentation)
dcslam_add_test(NAME documentation_doc_init_matching_test
                SRCS doc_init_matching_test.cc DEPS dcslam_documentation)
dcslam_add_test(NAME documentation_doc_tracker_test
                SRCS doc_tracker_test.cc DEPS dcslam_documentation)
dcslam_add_test(NAME documentation_stage_test
                SRCS documentation_stage_test.cc DEPS dcslam_documentation)
