#include "slam_frontend/optimization/dual_bundle_adjuster.h"

#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <set>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/optimization/cost_functions.h"

namespace dcslam {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Everything optimized that does not live in the model.
struct DualState {
  Rigid3d cam0_from_cam2;
  double offset_s = 0;                     // Relative to the prior.
  std::map<image_t, double> base_s;        // t_doc + prior, relative s.
  std::map<image_t, double> correction_s;  // delta_i.
  std::optional<TrajectoryCorrection> trajectory;

  double Time(image_t id) const {
    return base_s.at(id) + offset_s + correction_s.at(id);
  }
};

DualState InitialState(const DualBundleInput& input,
                       const DualBundleAdjusterOptions& options,
                       const Reconstruction& model) {
  DualState state;
  state.cam0_from_cam2 =
      input.cam0_from_cam2_initial.value_or(input.cam0_from_cam2_prior);
  state.cam0_from_cam2.rotation.normalize();
  if (input.time_offset_initial_ns) {
    state.offset_s =
        (*input.time_offset_initial_ns - input.time_offset_prior_ns) * 1e-9;
  }
  for (const auto& kv : model.images) {
    const image_t id = kv.first;
    state.base_s[id] = input.localization->ToRelativeSeconds(
        input.image_timestamps_ns.at(id) + input.time_offset_prior_ns);
    auto it = input.image_time_corrections_initial_s.find(id);
    state.correction_s[id] =
        it == input.image_time_corrections_initial_s.end() ? 0.0 : it->second;
  }
  if (options.refine_trajectory) {
    state.trajectory.emplace(input.localization,
                             options.trajectory_control_interval_s);
  }
  return state;
}

// The (corrected) localization pose at t; false outside valid segments.
bool LocalizationPose(const DualBundleInput& input, const DualState& state,
                      double t, Rigid3d* world_from_cam0) {
  if (state.trajectory)
    return state.trajectory->WorldFromCam0(t, world_from_cam0);
  return input.localization->InterpolateAt(t, world_from_cam0);
}

double Rms(double sum_sq, int64_t n) {
  return n == 0 ? 0.0 : std::sqrt(sum_sq / static_cast<double>(n));
}

DualResidualStats ComputeStats(const DualBundleInput& input,
                               const DualState& state,
                               const Reconstruction& model) {
  DualResidualStats stats;
  std::vector<double> errors;
  double sum_sq = 0;
  for (const auto& [point_id, point] : model.points3D) {
    for (const TrackElement& el : point.track) {
      const Image& image = model.images.at(el.image_id);
      const Eigen::Vector3d p = image.cam_from_world * point.xyz;
      if (p.z() <= 0) continue;
      const double e = (model.cameras.at(image.camera_id).ImgFromCam(p) -
                        image.points2D[el.point2D_idx].xy)
                           .norm();
      errors.push_back(e);
      sum_sq += e * e;
    }
  }
  stats.num_observations = static_cast<int64_t>(errors.size());
  stats.reprojection_rmse_px = Rms(sum_sq, stats.num_observations);
  if (!errors.empty()) {
    stats.reprojection_max_px = *std::max_element(errors.begin(), errors.end());
    auto mid = errors.begin() + errors.size() / 2;
    std::nth_element(errors.begin(), mid, errors.end());
    stats.reprojection_median_px = *mid;
  }
  double trans_sq = 0, rot_sq = 0, corr_sq = 0;
  for (const auto& [image_id, image] : model.images) {
    const double correction = state.correction_s.at(image_id);
    corr_sq += correction * correction;
    stats.image_time_correction_max_s =
        std::max(stats.image_time_correction_max_s, std::abs(correction));
    Rigid3d world_from_cam0;
    if (!LocalizationPose(input, state, state.Time(image_id),
                          &world_from_cam0)) {
      continue;
    }
    const Rigid3d error =
        image.cam_from_world * (world_from_cam0 * state.cam0_from_cam2);
    trans_sq += error.translation.squaredNorm();
    const double angle = RotationAngleDeg(error.rotation);
    rot_sq += angle * angle;
    ++stats.num_pose_constraints;
  }
  stats.pose_translation_rms_m = Rms(trans_sq, stats.num_pose_constraints);
  stats.pose_rotation_rms_deg = Rms(rot_sq, stats.num_pose_constraints);
  stats.image_time_correction_rms_s =
      Rms(corr_sq, static_cast<int64_t>(model.images.size()));
  stats.time_offset_prior_residual_s = state.offset_s;
  const Rigid3d prior_error =
      input.cam0_from_cam2_prior.Inverse() * state.cam0_from_cam2;
  stats.extrinsic_prior_translation_m = prior_error.translation.norm();
  stats.extrinsic_prior_rotation_deg = RotationAngleDeg(prior_error.rotation);
  return stats;
}

std::unique_ptr<ceres::LossFunction> MakeLoss(DualLossType type, double scale) {
  switch (type) {
    case DualLossType::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case DualLossType::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
    case DualLossType::kTrivial:
      break;
  }
  return nullptr;
}

// Adds every term to a problem; owns the manifolds and losses, so it must
// outlive the problem.
class DualProblemBuilder {
 public:
  DualProblemBuilder(const DualBundleInput& input,
                     const DualBundleAdjusterOptions& options,
                     const std::vector<TrajectorySpan>& spans, bool robust,
                     DualState* state, Reconstruction* model)
      : input_(input),
        spans_(spans),
        options_(options),
        state_(state),
        model_(model),
        robust_(robust),
        reprojection_loss_(options.huber_delta_px),
        pose_loss_(MakeLoss(options.pose_loss, options.pose_loss_scale)),
        pose_sqrt_info_(SE3SqrtInformation(options.pose_sigma_deg * kDegToRad,
                                           options.pose_sigma_m)) {
    for (const auto& [id, camera] : model->cameras) {
      camera_fixed_[id] = ConstantParams(camera).size() == camera.params.size();
    }
  }

  void Build(ceres::Problem* problem) {
    AddReprojections(problem);
    AddPoseConstraints(problem);
    DCSLAM_CHECK(num_pose_constraints_ > 0,
                 "AdjustDualBundle: no image time lies inside the "
                 "localization trajectory (check the clock offset prior)");
    AddPriors(problem);
    if (state_->trajectory) AddTrajectoryFactors(problem);
    SetUpCameras(problem);
  }

  int64_t num_observations() const { return num_observations_; }
  int num_images_and_controls() const {
    return static_cast<int>(images_.size()) + num_controls_;
  }
  int num_controls() const { return num_controls_; }
  const std::vector<image_t>& unconstrained() const { return unconstrained_; }

 private:
  void SetUpPose(Rigid3d* pose, ceres::Problem* problem) {
    problem->SetManifold(pose->rotation.coeffs().data(), &quaternion_manifold_);
  }

  void AddReprojections(ceres::Problem* problem) {
    for (auto& [point_id, point] : model_->points3D) {
      for (const TrackElement& el : point.track) {
        Image& image = model_->images.at(el.image_id);
        if ((image.cam_from_world * point.xyz).z() <= 0) continue;
        Camera& camera = model_->cameras.at(image.camera_id);
        const Eigen::Vector2d& xy = image.points2D[el.point2D_idx].xy;
        ceres::LossFunction* loss = robust_ ? &reprojection_loss_ : nullptr;
        double* q = image.cam_from_world.rotation.coeffs().data();
        double* t = image.cam_from_world.translation.data();
        if (camera_fixed_.at(image.camera_id)) {
          problem->AddResidualBlock(CreateFixedCameraReprojectionCost(
                                        camera.model_id, camera.params, xy)
                                        .release(),
                                    loss, q, t, point.xyz.data());
        } else {
          problem->AddResidualBlock(
              CreateCameraReprojectionCost(camera.model_id, xy).release(), loss,
              q, t, point.xyz.data(), camera.params.data());
          cameras_.insert(image.camera_id);
        }
        ++num_observations_;
        if (images_.insert(el.image_id).second) {
          SetUpPose(&image.cam_from_world, problem);
        }
      }
    }
  }

  // Index of the span holding t, or -1.
  int FindSpan(double t) const {
    const Trajectory& traj = *input_.localization;
    const auto start = [&](const TrajectorySpan& span) {
      return traj.ToRelativeSeconds(traj.knots()[span.first_knot].timestamp_ns);
    };
    auto it = std::upper_bound(spans_.begin(), spans_.end(), t,
                               [&](double value, const TrajectorySpan& span) {
                                 return value < start(span);
                               });
    if (it == spans_.begin()) return -1;
    --it;
    const double end =
        traj.ToRelativeSeconds(traj.knots()[it->last_knot].timestamp_ns);
    return t <= end ? static_cast<int>(it - spans_.begin()) : -1;
  }

  void AddPoseConstraints(ceres::Problem* problem) {
    Rigid3d& t_dl = state_->cam0_from_cam2;
    for (auto& [image_id, image] : model_->images) {
      const double t = state_->Time(image_id);
      const int span = FindSpan(t);
      const int interval =
          state_->trajectory ? state_->trajectory->FindInterval(t) : 0;
      if (span < 0 || interval < 0) {
        unconstrained_.push_back(image_id);
        continue;
      }
      const double base = state_->base_s.at(image_id);
      std::vector<double*> blocks = {
          image.cam_from_world.rotation.coeffs().data(),
          image.cam_from_world.translation.data(),
          t_dl.rotation.coeffs().data(),
          t_dl.translation.data(),
          &state_->offset_s,
          &state_->correction_s.at(image_id)};
      std::unique_ptr<ceres::CostFunction> cost;
      if (state_->trajectory) {
        TrajectoryCorrection& traj = *state_->trajectory;
        cost = CreateCorrectedTrajectoryPoseCost(
            input_.localization, spans_[span], base, traj.Interval(interval),
            pose_sqrt_info_);
        for (const int k : {interval, interval + 1}) {
          blocks.push_back(traj.control(k).rotation.coeffs().data());
          blocks.push_back(traj.control(k).translation.data());
        }
        used_chains_.insert(traj.ChainOfControl(interval));
      } else {
        cost = CreateTrajectoryPoseCost(input_.localization, spans_[span], base,
                                        pose_sqrt_info_);
      }
      problem->AddResidualBlock(cost.release(), pose_loss_.get(), blocks);
      if (images_.insert(image_id).second) {
        SetUpPose(&image.cam_from_world, problem);
      }
      constrained_.push_back(image_id);
      ++num_pose_constraints_;
    }
  }

  // Time and extrinsic priors, or constant blocks.
  void AddPriors(ceres::Problem* problem) {
    if (options_.refine_time_offset) {
      problem->AddResidualBlock(
          CreateScalarPriorCost(0.0, input_.time_offset_sigma_s).release(),
          nullptr, &state_->offset_s);
    } else {
      problem->SetParameterBlockConstant(&state_->offset_s);
    }
    for (const image_t id : constrained_) {
      double* correction = &state_->correction_s.at(id);
      if (options_.refine_image_times) {
        problem->AddResidualBlock(
            CreateScalarPriorCost(0.0, options_.image_time_sigma_s).release(),
            nullptr, correction);
      } else {
        problem->SetParameterBlockConstant(correction);
      }
    }
    Rigid3d& t_dl = state_->cam0_from_cam2;
    SetUpPose(&t_dl, problem);
    if (options_.refine_extrinsics) {
      // Log(prior^-1 * T_dl), the form of CreatePosePriorCost.
      problem->AddResidualBlock(
          CreatePosePriorCost(
              input_.cam0_from_cam2_prior,
              SE3SqrtInformation(input_.extrinsic_sigma_deg * kDegToRad,
                                 input_.extrinsic_sigma_m))
              .release(),
          nullptr, t_dl.rotation.coeffs().data(), t_dl.translation.data());
    } else {
      problem->SetParameterBlockConstant(t_dl.rotation.coeffs().data());
      problem->SetParameterBlockConstant(t_dl.translation.data());
    }
  }

  void AddTrajectoryFactors(ceres::Problem* problem) {
    TrajectoryCorrection& traj = *state_->trajectory;
    const DualBundleAdjusterOptions& o = options_;
    const Matrix6d chain_prior_info =
        SE3SqrtInformation(o.trajectory_chain_prior_sigma_deg * kDegToRad,
                           o.trajectory_chain_prior_sigma_m);
    for (const size_t c : used_chains_) {
      const TrajectoryCorrection::Chain& chain = traj.chains()[c];
      const size_t first = chain.first_control;
      const size_t end = first + chain.num_controls;
      for (size_t k = first; k + 1 < end; ++k) {
        const double length = traj.IntervalPathLength(k);
        const double dt = traj.ControlTime(k + 1) - traj.ControlTime(k);
        const Matrix6d info =
            SE3SqrtInformation((o.trajectory_drift_deg_per_m * length +
                                o.trajectory_drift_deg_per_s * dt) *
                                   kDegToRad,
                               o.trajectory_drift_m_per_m * length +
                                   o.trajectory_drift_m_per_s * dt);
        Rigid3d& a = traj.control(k);
        Rigid3d& b = traj.control(k + 1);
        problem->AddResidualBlock(
            CreateControlRelativeMotionCost(
                traj.OriginalControl(k).Inverse() * traj.OriginalControl(k + 1),
                info)
                .release(),
            nullptr, a.rotation.coeffs().data(), a.translation.data(),
            b.rotation.coeffs().data(), b.translation.data());
      }
      for (size_t k = first; k < end; ++k) SetUpPose(&traj.control(k), problem);
      Rigid3d& head = traj.control(first);
      if (c == 0) {
        problem->SetParameterBlockConstant(head.rotation.coeffs().data());
        problem->SetParameterBlockConstant(head.translation.data());
      } else {
        // Log(original^-1 * control): CreatePosePriorCost's form.
        problem->AddResidualBlock(
            CreatePosePriorCost(traj.OriginalControl(first), chain_prior_info)
                .release(),
            nullptr, head.rotation.coeffs().data(), head.translation.data());
      }
      num_controls_ += static_cast<int>(chain.num_controls);
    }
  }

  // Indices of the camera parameters held constant.
  std::vector<int> ConstantParams(const Camera& camera) const {
    std::vector<int> constant;
    const auto add = [&](const std::vector<size_t>& idxs) {
      for (const size_t i : idxs) constant.push_back(static_cast<int>(i));
    };
    if (!options_.refine_focal_length) add(camera.FocalLengthIdxs());
    if (!options_.refine_principal_point) add(camera.PrincipalPointIdxs());
    if (!options_.refine_extra_params) add(camera.ExtraParamsIdxs());
    return constant;
  }

  // Partly constant intrinsics: a SubsetManifold (fully constant cameras
  // are baked into their costs).
  void SetUpCameras(ceres::Problem* problem) {
    for (const camera_t id : cameras_) {
      Camera& camera = model_->cameras.at(id);
      const std::vector<int> constant = ConstantParams(camera);
      if (constant.empty()) continue;
      subset_manifolds_.push_back(std::make_unique<ceres::SubsetManifold>(
          static_cast<int>(camera.params.size()), constant));
      problem->SetManifold(camera.params.data(),
                           subset_manifolds_.back().get());
    }
  }

  const DualBundleInput& input_;
  const std::vector<TrajectorySpan>& spans_;
  const DualBundleAdjusterOptions& options_;
  DualState* state_;
  Reconstruction* model_;
  bool robust_;
  ceres::HuberLoss reprojection_loss_;
  std::unique_ptr<ceres::LossFunction> pose_loss_;
  ceres::EigenQuaternionManifold quaternion_manifold_;
  std::vector<std::unique_ptr<ceres::Manifold>> subset_manifolds_;
  Matrix6d pose_sqrt_info_;
  std::map<camera_t, bool> camera_fixed_;  // All intrinsics constant.
  std::set<camera_t> cameras_;             // Refined (in the problem).
  std::set<image_t> images_;
  std::set<size_t> used_chains_;
  std::vector<image_t> constrained_;
  std::vector<image_t> unconstrained_;
  int num_pose_constraints_ = 0;
  int64_t num_observations_ = 0;
  int num_controls_ = 0;
};

ceres::Solver::Options SolverOptions(const DualBundleAdjusterOptions& options,
                                     const DualProblemBuilder& builder) {
  ceres::Solver::Options solver;
  solver.max_num_iterations = options.max_num_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.num_threads = options.num_threads;
  solver.minimizer_progress_to_stdout = options.show_progress;
  solver.logging_type =
      options.show_progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  const bool sparse = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(
      solver.sparse_linear_algebra_library_type);
  const int n = builder.num_images_and_controls();
  if (builder.num_observations() == 0) {  // No points to eliminate.
    solver.linear_solver_type =
        sparse ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
    return solver;
  }
  if (n <= options.max_images_dense_schur) {
    solver.linear_solver_type = ceres::DENSE_SCHUR;
  } else if (n <= options.max_images_sparse_schur && sparse) {
    solver.linear_solver_type = ceres::SPARSE_SCHUR;
  } else {
    solver.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver.preconditioner_type = ceres::SCHUR_JACOBI;
  }
  // No explicit ordering: a ParameterBlockOrdering sorts each group by
  // address, so runs would differ in the last bits. Ceres' own (stable, in
  // insertion order) independent set eliminates the lowest-degree blocks
  // first: the points, and the per-image time corrections.
  return solver;
}

// The largest angle (rad) between the rays from two of the track's
// cameras to the point.
double MaxTriangulationAngle(const Point3D& point,
                             const Reconstruction& model) {
  std::vector<Eigen::Vector3d> rays;
  for (const TrackElement& el : point.track) {
    rays.push_back((model.images.at(el.image_id).ProjectionCenter() - point.xyz)
                       .normalized());
  }
  double min_cos = 1.0;
  for (size_t i = 0; i < rays.size(); ++i) {
    for (size_t j = i + 1; j < rays.size(); ++j) {
      min_cos = std::min(min_cos, rays[i].dot(rays[j]));
    }
  }
  return std::acos(std::clamp(min_cos, -1.0, 1.0));
}

// COLMAP's filter: unlink observations with a large error or behind the
// camera; delete points left with < 2 or with too small a triangulation
// angle. Returns {removed, deleted}.
std::pair<int64_t, int64_t> FilterObservations(double max_error_px,
                                               double min_angle_rad,
                                               Reconstruction* model) {
  int64_t removed = 0;
  std::vector<point3D_t> to_delete;
  for (auto& [point_id, point] : model->points3D) {
    std::vector<TrackElement> kept;
    for (const TrackElement& el : point.track) {
      Image& image = model->images.at(el.image_id);
      const Eigen::Vector3d p = image.cam_from_world * point.xyz;
      Point2D& point2D = image.points2D[el.point2D_idx];
      const bool ok =
          p.z() > 0 &&
          (model->cameras.at(image.camera_id).ImgFromCam(p) - point2D.xy)
                  .norm() <= max_error_px;
      if (ok) {
        kept.push_back(el);
      } else {
        point2D.point3D_id = kInvalidPoint3DId;
        ++removed;
      }
    }
    point.track = std::move(kept);
    if (point.track.size() < 2 ||
        MaxTriangulationAngle(point, *model) < min_angle_rad) {
      to_delete.push_back(point_id);
    }
  }
  for (const point3D_t id : to_delete) model->DeletePoint3D(id);
  return {removed, static_cast<int64_t>(to_delete.size())};
}

void FillOutputs(const DualBundleInput& input, const DualState& state,
                 const Reconstruction& model, DualBundleResult* result) {
  result->cam0_from_cam2 = state.cam0_from_cam2;
  result->time_offset_ns =
      input.time_offset_prior_ns + std::llround(state.offset_s * 1e9);
  result->time_offset_s = result->time_offset_ns * 1e-9;
  for (const auto& kv : model.images) {
    const image_t id = kv.first;
    const double correction = state.correction_s.at(id);
    result->image_time_corrections_s[id] = correction;
    result->localization_times_ns[id] =
        input.image_timestamps_ns.at(id) + input.time_offset_prior_ns +
        std::llround((state.offset_s + correction) * 1e9);
  }
  if (!state.trajectory) return;
  result->refined_trajectory = state.trajectory->Apply();
  const std::vector<TimedPose>& before = input.localization->knots();
  const std::vector<TimedPose>& after = result->refined_trajectory->knots();
  for (size_t j = 0; j < before.size(); ++j) {
    const Rigid3d delta =
        before[j].world_from_cam.Inverse() * after[j].world_from_cam;
    result->max_trajectory_correction_m =
        std::max(result->max_trajectory_correction_m,
                 (after[j].world_from_cam.translation -
                  before[j].world_from_cam.translation)
                     .norm());
    result->max_trajectory_correction_deg =
        std::max(result->max_trajectory_correction_deg,
                 RotationAngleDeg(delta.rotation));
  }
}

// One solve (robust: Huber on reprojection and the robust stopping
// tolerance), then the filter; returns the number of removed observations.
int64_t SolveAndFilter(const DualBundleInput& input,
                       const DualBundleAdjusterOptions& options,
                       const std::vector<TrajectorySpan>& spans, bool robust,
                       DualState* state, Reconstruction* model,
                       DualBundleResult* result) {
  Timer timer;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // The builder owns manifolds and losses: it must outlive the problem.
  DualProblemBuilder builder(input, options, spans,
                             robust || options.robust_refinement, state, model);
  ceres::Problem problem(problem_options);
  builder.Build(&problem);
  ceres::Solver::Options solver_options = SolverOptions(options, builder);
  if (robust) {
    solver_options.function_tolerance =
        std::max(options.function_tolerance, options.robust_function_tolerance);
  }
  result->setup_ms += timer.ElapsedMs();

  timer.Restart();
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result->solve_ms += timer.ElapsedMs();
  if (options.show_progress) std::cout << summary.FullReport() << "\n";
  DCSLAM_CHECK(summary.IsSolutionUsable(),
               "AdjustDualBundle: solver failed: " << summary.message);
  if (result->num_solves == 0) result->initial_cost = summary.initial_cost;
  result->final_cost = summary.final_cost;
  ++result->num_solves;
  result->num_iterations += static_cast<int>(summary.iterations.size()) - 1;
  result->termination =
      ceres::TerminationTypeToString(summary.termination_type);
  result->linear_solver =
      ceres::LinearSolverTypeToString(summary.linear_solver_type_used);
  result->num_trajectory_controls = builder.num_controls();
  result->images_without_pose_constraint = builder.unconstrained();

  timer.Restart();
  const auto [removed, deleted] = FilterObservations(
      options.max_reprojection_error_px,
      options.min_triangulation_angle_deg * M_PI / 180.0, model);
  result->filter_ms += timer.ElapsedMs();
  result->observations_removed_per_round.push_back(removed);
  result->points_deleted_per_round.push_back(deleted);
  return removed;
}

}  // namespace

DualBundleResult AdjustDualBundle(const DualBundleInput& input,
                                  const DualBundleAdjusterOptions& options,
                                  Reconstruction* model) {
  const Timer total_timer;
  options.Check();
  DCSLAM_CHECK(model != nullptr, "AdjustDualBundle: null model");
  CheckDualBundleInput(input, *model);
  for (auto& kv : model->images) kv.second.cam_from_world.rotation.normalize();

  DualBundleResult result;
  DualState state = InitialState(input, options, *model);
  const std::vector<TrajectorySpan> spans =
      ValidTrajectorySpans(*input.localization);
  result.before = ComputeStats(input, state, *model);
  // Robust rounds expose outliers for the filter; the refinement then
  // converges on the inliers (see the options).
  for (int round = 0; round < options.num_outlier_rounds; ++round) {
    if (SolveAndFilter(input, options, spans, true, &state, model, &result) ==
        0) {
      break;
    }
  }
  SolveAndFilter(input, options, spans, false, &state, model, &result);
  for (auto& kv : model->images) kv.second.cam_from_world.rotation.normalize();
  state.cam0_from_cam2.rotation.normalize();
  model->UpdateReprojectionErrors();
  result.after = ComputeStats(input, state, *model);
  FillOutputs(input, state, *model, &result);
  result.total_ms = total_timer.ElapsedMs();
  return result;
}

}  // namespace dcslam
