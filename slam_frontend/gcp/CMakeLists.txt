dcslam_add_library(NAME dcslam_gcp SRCS apriltag_detector.cc apriltag_refine.cc
  DEPS apriltag::apriltag ${OpenCV_LIBS} Eigen3::Eigen dcslam_util)

dcslam_add_test(NAME gcp_apriltag_detector_test SRCS apriltag_detector_test.cc
                DEPS dcslam_gcp)
