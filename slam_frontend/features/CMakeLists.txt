# ORB features (pyramid, FAST + quadtree, steered BRIEF), keypoint grid,
# keypoint undistortion and rectified stereo matching.
dcslam_add_library(NAME dcslam_features
  SRCS orb_pattern.cc keypoint_distribution.cc orb_extractor.cc
       keypoint_grid.cc undistort.cc stereo_matcher.cc
  DEPS dcslam_sensor dcslam_util Eigen3::Eigen opencv_features2d
       opencv_imgproc opencv_core)

dcslam_add_test(NAME features_orb_pattern_test SRCS orb_pattern_test.cc
                DEPS dcslam_features)
dcslam_add_test(NAME features_keypoint_distribution_test
                SRCS keypoint_distribution_test.cc DEPS dcslam_features)
dcslam_add_test(NAME features_orb_convention_test SRCS orb_convention_test.cc
                DEPS dcslam_features ${OpenCV_LIBS})
dcslam_add_test(NAME features_orb_extractor_test SRCS orb_extractor_test.cc
                DEPS dcslam_features ${OpenCV_LIBS})
dcslam_add_test(NAME features_keypoint_grid_test SRCS keypoint_grid_test.cc
                DEPS dcslam_features)
dcslam_add_test(NAME features_undistort_test SRCS undistort_test.cc
                DEPS dcslam_features)
dcslam_add_test(NAME features_stereo_matcher_test SRCS stereo_matcher_test.cc
                DEPS dcslam_features dcslam_simulator ${OpenCV_LIBS})
