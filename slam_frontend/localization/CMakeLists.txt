# Stereo localization SLAM: tracking, local mapping, loop closing, and the
# pipeline that runs them.
dcslam_add_library(NAME dcslam_localization
  SRCS stage_timer.cc frame_builder.cc tracker.cc tracker_tracking.cc
       local_mapper.cc local_mapper_steps.cc local_mapper_ba.cc
       local_map_tracking.cc group_bundle_adjustment.cc localization_mapper.cc localization_run.cc localization_input.cc
       localization_output.cc localization_stage.cc slam_database_rows.cc vocabulary_training.cc
       loop_closer.cc loop_correction.cc loop_optimization.cc
  DEPS dcslam_slam_map dcslam_matching dcslam_optimization dcslam_features
       dcslam_bow dcslam_dataset dcslam_database dcslam_reconstruction
       dcslam_workspace dcslam_util Threads::Threads ${OpenCV_LIBS})
target_compile_definitions(dcslam_localization PRIVATE
  DCSLAM_DEFAULT_VOCABULARY_PATH="${DCSLAM_SOURCE_DIR}/slam_frontend/bow/data/default.dcvoc")

dcslam_add_test(NAME localization_input_test SRCS localization_input_test.cc
                DEPS dcslam_localization)

dcslam_add_test(NAME localization_loop_closer_test SRCS loop_closer_test.cc DEPS dcslam_localization)
