// Pose-only optimisation of one frame against fixed landmarks, as ORB-SLAM2's
// Optimizer::PoseOptimization: a few rounds of Levenberg-Marquardt with a
// Huber kernel, re-classifying every observation by its chi2 after each
// round and optimising only the inliers in the next one.
#pragma once

#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/optimization/observation.h"
#include "slam_frontend/optimization/stereo_camera.h"

namespace dcslam {

struct PoseOptimizerOptions {
  int num_rounds = 4;
  int iterations_per_round = 10;
  // Outlier thresholds on chi2 (2 / 3 dof at 95%); also Huber deltas = sqrt.
  double chi2_mono = 5.991;
  double chi2_stereo = 7.815;
  // ORB-SLAM drops the robust kernel in the last round.
  bool robust_last_round = false;
  // Stop early (keeping the last pose) once fewer inliers remain; ORB-SLAM
  // uses 10. Fewer inliers than this also skip the first round.
  int min_inliers = 10;
  void Check() const;
};

struct PoseOptimizerResult {
  int num_inliers = 0;
  // The last round's solver met its tolerances (not the iteration limit).
  bool converged = false;
  // Ceres cost 0.5 * sum rho(chi2) of the last round's inliers.
  double final_cost = 0;
};

// Optimises cam_from_world with the landmarks fixed. points_world[i] is the
// landmark of observations[i]. is_outlier (in/out, size = observations; an
// empty vector means "all inliers") may start with outliers flagged, which
// the first round skips; each round then re-classifies every observation
// (also previously rejected ones) by its chi2. Points behind the camera are
// outliers. Rounds continue from the previous round's pose. With no usable
// observation the pose is left unchanged and num_inliers is 0.
PoseOptimizerResult OptimizePose(
    const StereoCamera& camera,
    const std::vector<Eigen::Vector3d>& points_world,
    const std::vector<Observation>& observations,
    const PoseOptimizerOptions& options, Rigid3d* cam_from_world,
    std::vector<char>* is_outlier);

}  // namespace dcslam
