# Walking motion and dual-camera rig of the survey simulator.
dcslam_add_library(NAME dcslam_survey_path
  SRCS survey_path.cc survey_rig.cc
  DEPS dcslam_geometry dcslam_sensor dcslam_dataset dcslam_util)

dcslam_add_test(NAME survey_path_path_test SRCS survey_path_test.cc
                DEPS dcslam_survey_path)
dcslam_add_test(NAME survey_path_rig_test SRCS survey_rig_test.cc
                DEPS dcslam_survey_path)
