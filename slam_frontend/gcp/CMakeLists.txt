# AprilTag ground control points: detection, the surface mesh, tag
# localization and the comparison with a reference (dcslam_gcp); the
# gcp_evaluator command's stage and outputs (dcslam_gcp_evaluator).
dcslam_add_library(NAME dcslam_gcp
  SRCS apriltag_detector.cc apriltag_refine.cc surface_mesh.cc
       tag_localizer.cc gcp_comparison.cc
  DEPS apriltag::apriltag ${OpenCV_LIBS} Eigen3::Eigen dcslam_reconstruction
       dcslam_dataset dcslam_geometry dcslam_util)

dcslam_add_library(NAME dcslam_gcp_evaluator
  SRCS gcp_evaluator.cc gcp_outputs.cc
  DEPS dcslam_gcp dcslam_workspace dcslam_ply dcslam_plot dcslam_reconstruction
       dcslam_dataset dcslam_util)

dcslam_add_test(NAME gcp_apriltag_detector_test SRCS apriltag_detector_test.cc
                DEPS dcslam_gcp)
dcslam_add_test(NAME gcp_surface_mesh_test SRCS surface_mesh_test.cc
                DEPS dcslam_gcp)
dcslam_add_test(NAME gcp_tag_localizer_test SRCS tag_localizer_test.cc
                DEPS dcslam_gcp)
dcslam_add_test(NAME gcp_comparison_test SRCS gcp_comparison_test.cc
                DEPS dcslam_gcp)
