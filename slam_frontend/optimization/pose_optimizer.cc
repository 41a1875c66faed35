#include "slam_frontend/optimization/pose_optimizer.h"

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <cmath>
#include <memory>

#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/cost_functions.h"

namespace dcslam {

void PoseOptimizerOptions::Check() const {
  DCSLAM_CHECK(
      num_rounds >= 1,
      "PoseOptimizerOptions: num_rounds must be >= 1, got " << num_rounds);
  DCSLAM_CHECK(iterations_per_round >= 1,
               "PoseOptimizerOptions: iterations_per_round must be >= 1, got "
                   << iterations_per_round);
  DCSLAM_CHECK(std::isfinite(chi2_mono) && chi2_mono > 0 &&
                   std::isfinite(chi2_stereo) && chi2_stereo > 0,
               "PoseOptimizerOptions: chi2 thresholds must be positive, got "
                   << chi2_mono << " / " << chi2_stereo);
  DCSLAM_CHECK(
      min_inliers >= 0,
      "PoseOptimizerOptions: min_inliers must be >= 0, got " << min_inliers);
}

namespace {

void CheckPoseInput(const StereoCamera& camera,
                    const std::vector<Eigen::Vector3d>& points_world,
                    const std::vector<Observation>& observations,
                    const Rigid3d* cam_from_world,
                    const std::vector<char>* is_outlier) {
  DCSLAM_CHECK(cam_from_world != nullptr && is_outlier != nullptr,
               "OptimizePose: null output pointer");
  DCSLAM_CHECK(points_world.size() == observations.size(),
               "OptimizePose: " << points_world.size() << " points but "
                                << observations.size() << " observations");
  DCSLAM_CHECK(is_outlier->empty() || is_outlier->size() == observations.size(),
               "OptimizePose: is_outlier has " << is_outlier->size()
                                               << " entries, expected "
                                               << observations.size());
  DCSLAM_CHECK(cam_from_world->translation.allFinite() &&
                   cam_from_world->rotation.coeffs().allFinite() &&
                   cam_from_world->rotation.norm() > 1e-6,
               "OptimizePose: invalid initial pose");
  for (size_t i = 0; i < observations.size(); ++i) {
    CheckObservation(camera, observations[i]);
    DCSLAM_CHECK(points_world[i].allFinite(),
                 "OptimizePose: point " << i << " is not finite");
  }
}

// Re-classifies every observation at the given pose; returns the inliers.
int Classify(const StereoCamera& camera,
             const std::vector<Eigen::Vector3d>& points_world,
             const std::vector<Observation>& observations,
             const PoseOptimizerOptions& options, const Rigid3d& cam_from_world,
             std::vector<char>* is_outlier) {
  int num_inliers = 0;
  for (size_t i = 0; i < observations.size(); ++i) {
    const bool outlier = IsOutlierObservation(
        camera, observations[i], cam_from_world * points_world[i],
        options.chi2_mono, options.chi2_stereo);
    (*is_outlier)[i] = outlier ? 1 : 0;
    num_inliers += outlier ? 0 : 1;
  }
  return num_inliers;
}

ceres::Solver::Options PoseSolverOptions(int max_iterations) {
  ceres::Solver::Options options;
  // 6 tangent parameters: the normal equations are tiny and cheapest.
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = max_iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  return options;
}

}  // namespace

PoseOptimizerResult OptimizePose(
    const StereoCamera& camera,
    const std::vector<Eigen::Vector3d>& points_world,
    const std::vector<Observation>& observations,
    const PoseOptimizerOptions& options, Rigid3d* cam_from_world,
    std::vector<char>* is_outlier) {
  camera.Check();
  options.Check();
  CheckPoseInput(camera, points_world, observations, cam_from_world,
                 is_outlier);
  const size_t n = observations.size();
  if (is_outlier->empty()) is_outlier->assign(n, 0);

  // The solver works on copies; the caller's pose changes only on success.
  Rigid3d pose(cam_from_world->rotation.normalized(),
               cam_from_world->translation);
  int num_active = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(*is_outlier)[i] && !((pose * points_world[i]).z() > 0)) {
      (*is_outlier)[i] = 1;  // Behind the camera: unusable from the start.
    }
    num_active += (*is_outlier)[i] ? 0 : 1;
  }
  PoseOptimizerResult result;
  result.num_inliers = num_active;
  if (num_active == 0 || num_active < options.min_inliers) return result;

  // One problem for all rounds; residual blocks are removed and re-added as
  // observations change class, so cost functions and losses stay ours (and
  // are declared first, to outlive the problem).
  ceres::EigenQuaternionManifold quaternion_manifold;
  ceres::HuberLoss huber_mono(std::sqrt(options.chi2_mono));
  ceres::HuberLoss huber_stereo(std::sqrt(options.chi2_stereo));
  std::vector<std::unique_ptr<ceres::CostFunction>> costs(n);
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.enable_fast_removal = true;
  ceres::Problem problem(problem_options);
  double* q = pose.rotation.coeffs().data();
  double* t = pose.translation.data();
  problem.AddParameterBlock(q, 4, &quaternion_manifold);
  problem.AddParameterBlock(t, 3);
  std::vector<ceres::ResidualBlockId> blocks(n, nullptr);
  bool blocks_robust = true;
  const ceres::Solver::Options solver_options =
      PoseSolverOptions(options.iterations_per_round);

  for (int round = 0; round < options.num_rounds; ++round) {
    const bool robust =
        options.robust_last_round || round + 1 < options.num_rounds;
    num_active = 0;
    for (size_t i = 0; i < n; ++i) {
      const bool active = !(*is_outlier)[i];
      if (blocks[i] != nullptr && (!active || robust != blocks_robust)) {
        problem.RemoveResidualBlock(blocks[i]);
        blocks[i] = nullptr;
      }
      if (!active) continue;
      ++num_active;
      if (blocks[i] != nullptr) continue;
      if (costs[i] == nullptr) {
        costs[i] = CreatePoseReprojectionCost(camera, observations[i],
                                              points_world[i]);
      }
      ceres::LossFunction* loss = nullptr;
      if (robust) {
        loss = observations[i].IsStereo() ? &huber_stereo : &huber_mono;
      }
      blocks[i] = problem.AddResidualBlock(costs[i].get(), loss, q, t);
    }
    blocks_robust = robust;
    // Too few inliers left: keep the previous round's pose and classes.
    if (num_active == 0 || (round > 0 && num_active < options.min_inliers)) {
      break;
    }

    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (!summary.IsSolutionUsable()) break;
    pose.rotation.normalize();
    *cam_from_world = pose;
    result.converged = summary.termination_type == ceres::CONVERGENCE;
    result.final_cost = summary.final_cost;
    result.num_inliers =
        Classify(camera, points_world, observations, options, pose, is_outlier);
  }
  return result;
}

}  // namespace dcslam
