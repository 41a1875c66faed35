# The survey simulator: scene, renderer and dataset writer.
dcslam_add_library(NAME dcslam_simulator
  SRCS procedural.cc terrain.cc objects.cc scene.cc renderer.cc
       survey.cc survey_options.cc survey_output.cc
  DEPS dcslam_ground_texture dcslam_survey_path dcslam_gcp dcslam_dataset
       dcslam_reconstruction dcslam_geometry dcslam_sensor dcslam_util
       ${OpenCV_LIBS} Threads::Threads)

dcslam_add_test(NAME simulator_terrain_test SRCS terrain_test.cc
                DEPS dcslam_simulator)
dcslam_add_test(NAME simulator_renderer_test SRCS renderer_test.cc
                DEPS dcslam_simulator ${OpenCV_LIBS} TIMEOUT 300)
dcslam_add_test(NAME simulator_survey_test SRCS survey_test.cc
                DEPS dcslam_simulator TIMEOUT 300)
