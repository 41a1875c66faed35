// Local / global bundle adjustment of keyframe poses and landmarks, as
// ORB-SLAM2's Optimizer::LocalBundleAdjustment: a robust stage, removal of
// outliers (chi2, negative depth), then a refinement stage without them.
// Works on plain data so map adapters can feed it any subset of the map.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/optimization/observation.h"
#include "slam_frontend/optimization/stereo_camera.h"

namespace dcslam {

struct BundleProblem {
  std::vector<Rigid3d> cam_from_world;  // poses (keyframes)
  std::vector<char> pose_fixed;         // same size
  std::vector<Eigen::Vector3d> points;  // landmarks (world)
  std::vector<char> point_fixed;        // optional, empty = all free
  struct Obs {
    uint32_t pose = 0, point = 0;
    Observation obs;
  };
  std::vector<Obs> observations;
  // Soft relative-pose constraints (e.g. tying a sub-map to its parent over
  // a tracking gap, or odometry). residual = sqrt_information *
  // [phi; rho] of Log(b_from_a^-1 * (cam_b_from_world * world_from_cam_a)):
  // rotation first, then translation (see CreateRelativePoseCost).
  struct RelativePose {
    uint32_t pose_a = 0, pose_b = 0;
    Rigid3d b_from_a;
    Matrix6d sqrt_information = Matrix6d::Identity();
  };
  std::vector<RelativePose> relative_poses;
  // Soft absolute priors (e.g. the trajectory-predicted pose, fixing
  // monocular scale and gauge). residual = sqrt_information * [phi; rho] of
  // Log(cam_from_world_prior^-1 * cam_from_world[pose]), rotation first
  // (see CreatePosePriorCost). Priors on fixed poses are ignored.
  struct PosePrior {
    uint32_t pose = 0;
    Rigid3d cam_from_world;
    Matrix6d sqrt_information = Matrix6d::Identity();
  };
  std::vector<PosePrior> pose_priors;
};

struct BundleAdjusterOptions {
  // ORB-SLAM2 local BA: 5 robust iterations, remove outliers (chi2, negative
  // depth), 10 more without them. refine_iterations = 0 skips the second
  // stage.
  int initial_iterations = 5;
  int refine_iterations = 10;
  double chi2_mono = 5.991;
  double chi2_stereo = 7.815;
  bool robust_refine = false;
  int num_threads = 1;
  // DENSE_SCHUR up to this many free poses, SPARSE_SCHUR above (if Ceres has
  // a sparse backend), else ITERATIVE_SCHUR.
  int max_poses_dense_schur = 50;
  // Cooperative cancellation (ORB-SLAM's abort flag when a new keyframe
  // arrives), polled after every solver iteration. A cancelled run leaves
  // the problem unchanged and reports cancelled.
  const std::atomic<bool>* cancel = nullptr;
  void Check() const;
};

struct BundleAdjusterResult {
  bool cancelled = false;
  // Ceres costs (0.5 * sum of robustified squared residuals): initial_cost
  // at the start of the first stage, final_cost at the end of the last one.
  double initial_cost = 0, final_cost = 0;
  int num_outliers = 0;  // entries set in is_outlier
  double time_ms = 0;
};

// Optimises free poses and points in place. is_outlier (out, size =
// observations) marks observations the caller should erase: chi2 above the
// threshold or point behind the camera after the last stage. Observations
// whose point starts behind the camera never enter the optimisation. Poses
// and points without residuals stay unchanged. Gauge: the caller fixes poses
// (one for stereo, two for monocular) or pins it with pose_priors; an unfixed
// gauge is left to the solver's damping. Throws dcslam::Error for an empty
// problem, bad indices or size mismatches. On cancellation neither problem nor
// is_outlier change.
BundleAdjusterResult AdjustBundle(const StereoCamera& camera,
                                  const BundleAdjusterOptions& options,
                                  BundleProblem* problem,
                                  std::vector<char>* is_outlier);

}  // namespace dcslam
