#include "slam_frontend/optimization/bundle_adjuster.h"

#include <ceres/iteration_callback.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <cmath>
#include <memory>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/optimization/cost_functions.h"

namespace dcslam {

void BundleAdjusterOptions::Check() const {
  DCSLAM_CHECK(initial_iterations >= 1,
               "BundleAdjusterOptions: initial_iterations must be >= 1, got "
                   << initial_iterations);
  DCSLAM_CHECK(refine_iterations >= 0,
               "BundleAdjusterOptions: refine_iterations must be >= 0, got "
                   << refine_iterations);
  DCSLAM_CHECK(std::isfinite(chi2_mono) && chi2_mono > 0 &&
                   std::isfinite(chi2_stereo) && chi2_stereo > 0,
               "BundleAdjusterOptions: chi2 thresholds must be positive, got "
                   << chi2_mono << " / " << chi2_stereo);
  DCSLAM_CHECK(
      num_threads >= 1,
      "BundleAdjusterOptions: num_threads must be >= 1, got " << num_threads);
  DCSLAM_CHECK(max_poses_dense_schur >= 0,
               "BundleAdjusterOptions: max_poses_dense_schur must be >= 0, got "
                   << max_poses_dense_schur);
}

namespace {

bool IsValidPose(const Rigid3d& pose) {
  return pose.translation.allFinite() && pose.rotation.coeffs().allFinite() &&
         pose.rotation.norm() > 1e-6;
}

void CheckBundleProblem(const StereoCamera& camera, const BundleProblem& p) {
  const size_t num_poses = p.cam_from_world.size();
  const size_t num_points = p.points.size();
  DCSLAM_CHECK(
      num_poses > 0 && (!p.observations.empty() || !p.relative_poses.empty() ||
                        !p.pose_priors.empty()),
      "AdjustBundle: empty problem (" << num_poses << " poses, "
                                      << p.observations.size()
                                      << " observations)");
  DCSLAM_CHECK(p.pose_fixed.size() == num_poses, "AdjustBundle: pose_fixed has "
                                                     << p.pose_fixed.size()
                                                     << " entries for "
                                                     << num_poses << " poses");
  DCSLAM_CHECK(p.point_fixed.empty() || p.point_fixed.size() == num_points,
               "AdjustBundle: point_fixed has " << p.point_fixed.size()
                                                << " entries for " << num_points
                                                << " points");
  for (size_t i = 0; i < num_poses; ++i) {
    DCSLAM_CHECK(IsValidPose(p.cam_from_world[i]),
                 "AdjustBundle: pose " << i << " is invalid");
  }
  for (size_t i = 0; i < num_points; ++i) {
    DCSLAM_CHECK(p.points[i].allFinite(),
                 "AdjustBundle: point " << i << " is not finite");
  }
  for (size_t i = 0; i < p.observations.size(); ++i) {
    const BundleProblem::Obs& o = p.observations[i];
    DCSLAM_CHECK(o.pose < num_poses && o.point < num_points,
                 "AdjustBundle: observation "
                     << i << " references pose " << o.pose << " / point "
                     << o.point << " (have " << num_poses << " / " << num_points
                     << ")");
    CheckObservation(camera, o.obs);
  }
  for (size_t i = 0; i < p.relative_poses.size(); ++i) {
    const BundleProblem::RelativePose& r = p.relative_poses[i];
    DCSLAM_CHECK(
        r.pose_a < num_poses && r.pose_b < num_poses && r.pose_a != r.pose_b,
        "AdjustBundle: relative pose " << i << " links poses " << r.pose_a
                                       << " and " << r.pose_b << " (have "
                                       << num_poses << ")");
    DCSLAM_CHECK(IsValidPose(r.b_from_a) && r.sqrt_information.allFinite(),
                 "AdjustBundle: relative pose " << i << " is invalid");
  }
  for (size_t i = 0; i < p.pose_priors.size(); ++i) {
    const BundleProblem::PosePrior& prior = p.pose_priors[i];
    DCSLAM_CHECK(prior.pose < num_poses, "AdjustBundle: pose prior "
                                             << i << " references pose "
                                             << prior.pose << " (have "
                                             << num_poses << ")");
    DCSLAM_CHECK(
        IsValidPose(prior.cam_from_world) && prior.sqrt_information.allFinite(),
        "AdjustBundle: pose prior " << i << " is invalid");
  }
}

class CancelCallback : public ceres::IterationCallback {
 public:
  explicit CancelCallback(const std::atomic<bool>* cancel) : cancel_(cancel) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) final {
    return cancel_->load(std::memory_order_relaxed) ? ceres::SOLVER_ABORT
                                                    : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* cancel_;
};

// Working copies of the parameters, so that a cancelled run can leave the
// caller's problem untouched.
struct BundleState {
  std::vector<Rigid3d> poses;
  std::vector<Eigen::Vector3d> points;
};

class StageBuilder {
 public:
  StageBuilder(const StereoCamera& camera, const BundleAdjusterOptions& options,
               const BundleProblem& input, BundleState* state)
      : camera_(camera),
        input_(input),
        state_(state),
        huber_mono_(std::sqrt(options.chi2_mono)),
        huber_stereo_(std::sqrt(options.chi2_stereo)) {}

  // Adds the active observations, all relative poses and pose priors;
  // returns the number of free poses in the problem.
  int Build(const std::vector<char>& active, bool robust,
            ceres::Problem* problem) {
    pose_added_.assign(state_->poses.size(), 0);
    for (size_t i = 0; i < input_.observations.size(); ++i) {
      if (active[i]) AddObservation(input_.observations[i], robust, problem);
    }
    for (const BundleProblem::RelativePose& r : input_.relative_poses) {
      if (PoseFixed(r.pose_a) && PoseFixed(r.pose_b)) continue;
      Rigid3d& a = state_->poses[r.pose_a];
      Rigid3d& b = state_->poses[r.pose_b];
      problem->AddResidualBlock(
          CreateRelativePoseCost(r.b_from_a, r.sqrt_information).release(),
          nullptr, a.rotation.coeffs().data(), a.translation.data(),
          b.rotation.coeffs().data(), b.translation.data());
      SetUpPose(r.pose_a, problem);
      SetUpPose(r.pose_b, problem);
    }
    for (const BundleProblem::PosePrior& prior : input_.pose_priors) {
      if (PoseFixed(prior.pose)) continue;  // Constant residual.
      Rigid3d& pose = state_->poses[prior.pose];
      problem->AddResidualBlock(
          CreatePosePriorCost(prior.cam_from_world, prior.sqrt_information)
              .release(),
          nullptr, pose.rotation.coeffs().data(), pose.translation.data());
      SetUpPose(prior.pose, problem);
    }
    int num_free_poses = 0;
    for (size_t i = 0; i < pose_added_.size(); ++i) {
      num_free_poses += pose_added_[i] && !PoseFixed(i) ? 1 : 0;
    }
    return num_free_poses;
  }

 private:
  bool PoseFixed(size_t i) const { return input_.pose_fixed[i] != 0; }
  bool PointFixed(size_t i) const {
    return !input_.point_fixed.empty() && input_.point_fixed[i] != 0;
  }

  void AddObservation(const BundleProblem::Obs& o, bool robust,
                      ceres::Problem* problem) {
    const bool pose_fixed = PoseFixed(o.pose);
    const bool point_fixed = PointFixed(o.point);
    if (pose_fixed && point_fixed) return;  // Constant: nothing to optimise.
    ceres::LossFunction* loss = nullptr;
    if (robust) loss = o.obs.IsStereo() ? &huber_stereo_ : &huber_mono_;
    Rigid3d& pose = state_->poses[o.pose];
    double* q = pose.rotation.coeffs().data();
    double* t = pose.translation.data();
    double* x = state_->points[o.point].data();
    if (pose_fixed) {
      problem->AddResidualBlock(
          CreatePointReprojectionCost(camera_, o.obs, pose).release(), loss, x);
      return;
    }
    if (point_fixed) {
      problem->AddResidualBlock(
          CreatePoseReprojectionCost(camera_, o.obs, state_->points[o.point])
              .release(),
          loss, q, t);
    } else {
      problem->AddResidualBlock(
          CreateReprojectionCost(camera_, o.obs).release(), loss, q, t, x);
    }
    SetUpPose(o.pose, problem);
  }

  // Gives a pose's blocks their manifold (once) and holds fixed ones.
  void SetUpPose(size_t i, ceres::Problem* problem) {
    if (pose_added_[i]) return;
    pose_added_[i] = 1;
    Rigid3d& pose = state_->poses[i];
    problem->SetManifold(pose.rotation.coeffs().data(), &quaternion_manifold_);
    if (PoseFixed(i)) {
      problem->SetParameterBlockConstant(pose.rotation.coeffs().data());
      problem->SetParameterBlockConstant(pose.translation.data());
    }
  }

  const StereoCamera& camera_;
  const BundleProblem& input_;
  BundleState* state_;
  ceres::HuberLoss huber_mono_;
  ceres::HuberLoss huber_stereo_;
  ceres::EigenQuaternionManifold quaternion_manifold_;
  std::vector<char> pose_added_;
};

ceres::Solver::Options BundleSolverOptions(const BundleAdjusterOptions& options,
                                           int num_free_poses,
                                           int max_iterations) {
  ceres::Solver::Options solver;
  solver.max_num_iterations = max_iterations;
  solver.num_threads = options.num_threads;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  if (num_free_poses <= options.max_poses_dense_schur) {
    solver.linear_solver_type = ceres::DENSE_SCHUR;
  } else if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(
                 solver.sparse_linear_algebra_library_type)) {
    solver.linear_solver_type = ceres::SPARSE_SCHUR;
  } else {
    solver.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver.preconditioner_type = ceres::SCHUR_JACOBI;
  }
  return solver;
}

// Observations that are outliers at the current state (chi2 or depth).
std::vector<char> ClassifyObservations(const StereoCamera& camera,
                                       const BundleAdjusterOptions& options,
                                       const BundleProblem& input,
                                       const BundleState& state) {
  std::vector<char> outlier(input.observations.size(), 0);
  for (size_t i = 0; i < outlier.size(); ++i) {
    const BundleProblem::Obs& o = input.observations[i];
    outlier[i] = IsOutlierObservation(
        camera, o.obs, state.poses[o.pose] * state.points[o.point],
        options.chi2_mono, options.chi2_stereo);
  }
  return outlier;
}

struct StageOutcome {
  bool ran = false;
  bool cancelled = false;
  double initial_cost = 0, final_cost = 0;
};

StageOutcome RunStage(const StereoCamera& camera,
                      const BundleAdjusterOptions& options,
                      const BundleProblem& input,
                      const std::vector<char>& active, bool robust,
                      int max_iterations, BundleState* state) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  StageBuilder builder(camera, options, input, state);  // outlives problem
  ceres::Problem problem(problem_options);
  const int num_free_poses = builder.Build(active, robust, &problem);
  StageOutcome outcome;
  if (problem.NumResidualBlocks() == 0) return outcome;

  ceres::Solver::Options solver_options =
      BundleSolverOptions(options, num_free_poses, max_iterations);
  CancelCallback cancel_callback(options.cancel);
  if (options.cancel != nullptr) {
    solver_options.callbacks.push_back(&cancel_callback);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  outcome.ran = true;
  outcome.cancelled = summary.termination_type == ceres::USER_FAILURE;
  DCSLAM_CHECK(outcome.cancelled || summary.IsSolutionUsable(),
               "AdjustBundle: solver failed: " << summary.message);
  outcome.initial_cost = summary.initial_cost;
  outcome.final_cost = summary.final_cost;
  return outcome;
}

bool IsCancelled(const BundleAdjusterOptions& options) {
  return options.cancel != nullptr &&
         options.cancel->load(std::memory_order_relaxed);
}

}  // namespace

BundleAdjusterResult AdjustBundle(const StereoCamera& camera,
                                  const BundleAdjusterOptions& options,
                                  BundleProblem* problem,
                                  std::vector<char>* is_outlier) {
  const Timer timer;
  camera.Check();
  options.Check();
  DCSLAM_CHECK(problem != nullptr && is_outlier != nullptr,
               "AdjustBundle: null problem or output");
  CheckBundleProblem(camera, *problem);

  BundleState state{problem->cam_from_world, problem->points};
  for (Rigid3d& pose : state.poses) pose.rotation.normalize();
  BundleAdjusterResult result;

  // Stage 1 (robust): every observation whose point is in front.
  std::vector<char> active(problem->observations.size(), 0);
  for (size_t i = 0; i < active.size(); ++i) {
    const BundleProblem::Obs& o = problem->observations[i];
    active[i] = (state.poses[o.pose] * state.points[o.point]).z() > 0;
  }
  StageOutcome stage = RunStage(camera, options, *problem, active, true,
                                options.initial_iterations, &state);
  result.initial_cost = stage.initial_cost;
  result.final_cost = stage.final_cost;
  if (stage.cancelled || IsCancelled(options)) {
    result.cancelled = true;
    result.time_ms = timer.ElapsedMs();
    return result;
  }

  // Stage 2: drop the outliers, refine without (or with) the robust kernel.
  if (options.refine_iterations > 0) {
    const std::vector<char> outlier =
        ClassifyObservations(camera, options, *problem, state);
    for (size_t i = 0; i < active.size(); ++i) {
      active[i] = active[i] && !outlier[i];
    }
    stage = RunStage(camera, options, *problem, active, options.robust_refine,
                     options.refine_iterations, &state);
    if (stage.ran) result.final_cost = stage.final_cost;
    if (stage.cancelled) {
      result.cancelled = true;
      result.time_ms = timer.ElapsedMs();
      return result;
    }
  }

  *is_outlier = ClassifyObservations(camera, options, *problem, state);
  for (const char o : *is_outlier) result.num_outliers += o ? 1 : 0;
  for (size_t i = 0; i < state.poses.size(); ++i) {
    if (!problem->pose_fixed[i]) problem->cam_from_world[i] = state.poses[i];
  }
  for (size_t i = 0; i < state.points.size(); ++i) {
    if (problem->point_fixed.empty() || !problem->point_fixed[i]) {
      problem->points[i] = state.points[i];
    }
  }
  result.time_ms = timer.ElapsedMs();
  return result;
}

}  // namespace dcslam
