dcslam_add_library(NAME dcslam_optimization
  SRCS stereo_camera.cc cost_functions.cc pose_optimizer.cc bundle_adjuster.cc
       pose_graph.cc
  DEPS dcslam_geometry dcslam_util Ceres::ceres Eigen3::Eigen)

dcslam_add_test(NAME optimization_pose_optimizer_test
                SRCS pose_optimizer_test.cc DEPS dcslam_optimization)
dcslam_add_test(NAME optimization_bundle_adjuster_test
                SRCS bundle_adjuster_test.cc DEPS dcslam_optimization)
dcslam_add_test(NAME optimization_pose_graph_test SRCS pose_graph_test.cc
                DEPS dcslam_optimization)
dcslam_add_test(NAME optimization_cost_functions_test
                SRCS cost_functions_test.cc DEPS dcslam_optimization)

# The dual-camera bundle adjustment (unified map, issue 6).
dcslam_add_library(NAME dcslam_dual_optimization
  SRCS dual_cost_functions.cc dual_bundle_adjuster.cc
       dual_bundle_adjuster_trajectory.cc dual_bundle_adjuster_types.cc
  DEPS dcslam_optimization dcslam_reconstruction dcslam_sensor dcslam_geometry
       dcslam_util Ceres::ceres Eigen3::Eigen)
dcslam_add_test(NAME optimization_dual_cost_functions_test
                SRCS dual_cost_functions_test.cc DEPS dcslam_dual_optimization)
dcslam_add_test(NAME optimization_dual_bundle_adjuster_test
                SRCS dual_bundle_adjuster_test.cc DEPS dcslam_dual_optimization)
dcslam_add_test(NAME optimization_dual_bundle_adjuster_trajectory_test
                SRCS dual_bundle_adjuster_trajectory_test.cc
                DEPS dcslam_dual_optimization)
