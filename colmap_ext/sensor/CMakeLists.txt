# COLMAP camera models 0-10, Camera and image undistortion; see models.h.
# Ceres is public because models.h uses ceres::Jet.
dcslam_add_library(NAME dcslam_sensor
  SRCS camera.cc models.cc undistortion.cc
  DEPS dcslam_util Eigen3::Eigen Ceres::ceres ${OpenCV_LIBS})

dcslam_add_test(NAME sensor_models_test SRCS models_test.cc
                DEPS dcslam_sensor Ceres::ceres)
dcslam_add_test(NAME sensor_camera_test SRCS camera_test.cc
                DEPS dcslam_sensor)
# Compares against the colmap binary when it is on PATH (skips otherwise).
dcslam_add_test(NAME sensor_undistortion_test SRCS undistortion_test.cc
                DEPS dcslam_sensor ${OpenCV_LIBS} TIMEOUT 300)
