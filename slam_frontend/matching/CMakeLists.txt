# ORB-SLAM2-style descriptor searches (ORBmatcher) over the SLAM map.
dcslam_add_library(NAME dcslam_matching
  SRCS match_util.cc matcher.cc matcher_keyframe.cc
  DEPS dcslam_slam_map dcslam_features dcslam_bow dcslam_geometry dcslam_util
       Eigen3::Eigen)

dcslam_add_test(NAME matching_match_util_test SRCS match_util_test.cc
                DEPS dcslam_matching)
dcslam_add_test(NAME matching_projection_test SRCS matcher_projection_test.cc
                DEPS dcslam_matching)
dcslam_add_test(NAME matching_bow_test SRCS matcher_bow_test.cc
                DEPS dcslam_matching)
dcslam_add_test(NAME matching_fuse_test SRCS matcher_fuse_test.cc
                DEPS dcslam_matching)
