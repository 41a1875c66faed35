#include "slam_frontend/optimization/pose_graph.h"

#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <cmath>

#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/cost_functions.h"

namespace dcslam {

void PoseGraphOptions::Check() const {
  DCSLAM_CHECK(
      max_iterations >= 1,
      "PoseGraphOptions: max_iterations must be >= 1, got " << max_iterations);
  DCSLAM_CHECK(std::isfinite(rotation_weight) && rotation_weight > 0 &&
                   std::isfinite(translation_weight) && translation_weight > 0,
               "PoseGraphOptions: weights must be positive, got "
                   << rotation_weight << " / " << translation_weight);
  DCSLAM_CHECK(
      num_threads >= 1,
      "PoseGraphOptions: num_threads must be >= 1, got " << num_threads);
}

namespace {

bool IsValidPose(const Rigid3d& pose) {
  return pose.translation.allFinite() && pose.rotation.coeffs().allFinite() &&
         pose.rotation.norm() > 1e-6;
}

void CheckPoseGraphInput(const std::vector<PoseGraphEdge>& edges,
                         const std::vector<char>& fixed,
                         const std::vector<Rigid3d>* cam_from_world) {
  DCSLAM_CHECK(cam_from_world != nullptr, "OptimizePoseGraph: null poses");
  const size_t n = cam_from_world->size();
  DCSLAM_CHECK(fixed.size() == n, "OptimizePoseGraph: fixed has "
                                      << fixed.size() << " entries for " << n
                                      << " poses");
  for (size_t i = 0; i < n; ++i) {
    DCSLAM_CHECK(IsValidPose((*cam_from_world)[i]),
                 "OptimizePoseGraph: pose " << i << " is invalid");
  }
  for (size_t i = 0; i < edges.size(); ++i) {
    const PoseGraphEdge& e = edges[i];
    DCSLAM_CHECK(e.a < n && e.b < n && e.a != e.b,
                 "OptimizePoseGraph: edge " << i << " links poses " << e.a
                                            << " and " << e.b << " (have " << n
                                            << ")");
    DCSLAM_CHECK(std::isfinite(e.weight) && e.weight > 0,
                 "OptimizePoseGraph: edge " << i << " has weight " << e.weight);
    DCSLAM_CHECK(IsValidPose(e.b_from_a),
                 "OptimizePoseGraph: edge " << i << " has an invalid pose");
  }
}

}  // namespace

PoseGraphResult OptimizePoseGraph(const std::vector<PoseGraphEdge>& edges,
                                  const std::vector<char>& fixed,
                                  const PoseGraphOptions& options,
                                  std::vector<Rigid3d>* cam_from_world) {
  options.Check();
  CheckPoseGraphInput(edges, fixed, cam_from_world);
  PoseGraphResult result;
  std::vector<Rigid3d> poses = *cam_from_world;
  for (Rigid3d& pose : poses) pose.rotation.normalize();

  ceres::EigenQuaternionManifold quaternion_manifold;  // outlives problem
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::vector<char> added(poses.size(), 0);
  int num_free_residuals = 0;
  for (const PoseGraphEdge& e : edges) {
    if (fixed[e.a] && fixed[e.b]) continue;
    Matrix6d sqrt_information = Matrix6d::Zero();
    sqrt_information.diagonal().head<3>().setConstant(
        std::sqrt(e.weight * options.rotation_weight));
    sqrt_information.diagonal().tail<3>().setConstant(
        std::sqrt(e.weight * options.translation_weight));
    Rigid3d b_from_a = e.b_from_a;
    b_from_a.rotation.normalize();
    Rigid3d& a = poses[e.a];
    Rigid3d& b = poses[e.b];
    problem.AddResidualBlock(
        CreateRelativePoseCost(b_from_a, sqrt_information).release(), nullptr,
        a.rotation.coeffs().data(), a.translation.data(),
        b.rotation.coeffs().data(), b.translation.data());
    ++num_free_residuals;
    for (const uint32_t i : {e.a, e.b}) {
      if (added[i]) continue;
      added[i] = 1;
      problem.SetManifold(poses[i].rotation.coeffs().data(),
                          &quaternion_manifold);
      if (fixed[i]) {
        problem.SetParameterBlockConstant(poses[i].rotation.coeffs().data());
        problem.SetParameterBlockConstant(poses[i].translation.data());
      }
    }
  }
  if (num_free_residuals == 0) return result;

  ceres::Solver::Options solver;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = options.num_threads;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  // Pose graphs are sparse (chains plus a few loop edges).
  solver.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(
                                  solver.sparse_linear_algebra_library_type)
                                  ? ceres::SPARSE_NORMAL_CHOLESKY
                                  : ceres::DENSE_QR;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  DCSLAM_CHECK(summary.IsSolutionUsable(),
               "OptimizePoseGraph: solver failed: " << summary.message);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.iterations =
      summary.num_successful_steps + summary.num_unsuccessful_steps;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (added[i] && !fixed[i]) (*cam_from_world)[i] = poses[i];
  }
  return result;
}

}  // namespace dcslam
