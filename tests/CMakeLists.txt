# Integration tests against the colmap binary and the dcslam CLI.
dcslam_add_test(NAME colmap_model_test SRCS colmap_model_test.cc
                DEPS dcslam_synthetic LABELS integration TIMEOUT 300)
dcslam_add_test(NAME colmap_database_test SRCS colmap_database_test.cc
                DEPS dcslam_database dcslam_reconstruction ${OpenCV_LIBS}
                LABELS integration TIMEOUT 300)
dcslam_add_test(NAME cli_test SRCS cli_test.cc
                DEPS dcslam_reconstruction dcslam_util
                LABELS integration TIMEOUT 300)
