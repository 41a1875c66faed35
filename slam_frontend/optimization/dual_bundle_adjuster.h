// The unified optimization of the paper ("Global Optimization of the
// Ecosystem Map"), built like COLMAP 3.8's bundle adjuster, in one
// ceres::Problem on a COLMAP Reconstruction of documentation images:
//  1. Reprojection (Huber, px) of every track element, any COLMAP camera
//     model, optional refinement of focal length / principal point / extra
//     parameters (SubsetManifold).
//  2. Pose constraint E_i = X_d_i^-1 * X_l(t_i) * T_dl (world_from_cam2_i =
//     X_d_i, X_l the localization trajectory, T_dl = cam0_from_cam2) in SE3
//     log space, with exact d/dt through the trajectory interpolation; only
//     for images whose time lies in a valid trajectory span (others are
//     reported). A step that carries t_i past its span's end extrapolates
//     the end segment instead of failing (failed evaluations made Ceres
//     shrink its trust region for dozens of iterations).
//  3. Time t_i = t_doc_i + offset + delta_i (localization clock): one shared
//     clock offset with a prior, optional per-image jitter delta_i with a
//     zero prior. Times are a fixed base per image (relative seconds of
//     t_doc_i + offset prior, exact in int64) plus small parameters, so
//     doubles keep ns precision.
//  4. A prior on the single shared T_dl.
//  5. Outlier rounds with COLMAP's filter, then a refinement (see
//     num_outlier_rounds).
//
// Unlike the authors' code: SE3-log errors instead of a 7-vector difference,
// autodiff instead of numeric derivatives, optional robust loss on the pose
// constraints, and outliers are actually removed from the model.
//
// Observability (what the data can and cannot fix): the time offset needs
// speed changes or turns (at constant speed it equals a shift of T_dl along
// the track); T_dl's component along the rig's vertical is set by its prior
// when the rig only yaws (it equals a vertical shift of the whole
// documentation map); the focal length is nearly unobservable over flat
// ground (see refine_focal_length).
//
// refine_trajectory (beyond the paper): the localization trajectory becomes
// variable so that documentation landmarks shared between passes correct
// stereo drift. Design (TrajectoryCorrection below): every chain of valid
// trajectory segments (between breaks and gaps) gets control poses, corrected
// world_from_cam0 at uniformly spaced times about trajectory_control_interval_s
// apart (chain ends included). Between two controls the corrected pose is
// each control carrying the original pose rigidly along, blended by time
// (see CorrectedWorldFromCam0 in dual_cost_functions.h); at 60 Hz for 10 min
// this is 600 controls instead of 36k knots. Consecutive controls are tied by
// relative-motion factors that keep the stereo's own motion (body-frame SE3
// residual, sigma = drift per metre travelled * path length + drift per
// second * duration). The first control of the trajectory's first chain is
// constant (the world frame stays the first localization pose); every other
// chain's first control has a weak prior at its original pose, so no chain
// has a free gauge. There is no factor across breaks. Chains without any pose
// constraint stay as they are.
// Like a loop closure, the correction is least squares under the drift
// model: inconsistencies between overlapping passes are removed (tests: the
// shape error after a rigid fit drops 10x), but what overlap cannot see
// stays: a uniform scale error of the stereo, a rigid motion of everything
// about the first pose (weakly held by the first relative factors), and,
// for drift on one pass only, the share the drift model gives the other.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/geometry/trajectory.h"
#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"
#include "slam_frontend/optimization/dual_cost_functions.h"

namespace dcslam {

enum class DualLossType { kTrivial, kHuber, kCauchy };

struct DualBundleAdjusterOptions {
  // Reprojection (px, unweighted as in COLMAP): Huber delta of the robust
  // solves (COLMAP's loss scale).
  double huber_delta_px = 1.0;
  // Pose constraint sigmas: the error of the localization pose at an image
  // time (stereo noise, interpolation, jitter left after delta_i); loss in
  // sigma units. The rotation sigma also decides how much of the
  // documentation map's precise orientation reaches a refined trajectory.
  double pose_sigma_m = 0.02;
  double pose_sigma_deg = 0.3;
  DualLossType pose_loss = DualLossType::kTrivial;
  double pose_loss_scale = 3.0;

  // What is refined; held-constant blocks keep their initial value.
  bool refine_time_offset = true;
  bool refine_image_times = true;     // Per-image jitter delta_i.
  double image_time_sigma_s = 0.005;  // Prior delta_i / sigma.
  bool refine_extrinsics = true;      // T_dl.
  // Intrinsics are held by default (unlike COLMAP): the documentation camera
  // comes calibrated, and a downward camera translating over the ground is
  // a critical configuration for the focal length (focal and all depths
  // scale together; only sway breaks it: tests moved it 0.4-0.7 %).
  bool refine_focal_length = false;
  bool refine_principal_point = false;
  bool refine_extra_params = false;

  // Schedule: up to num_outlier_rounds robust solves (Huber), each followed
  // by COLMAP's filter (max error 4 px, points behind the camera, < 2
  // observations), stopping once the filter removes nothing; then one
  // refinement solve to full tolerance and a last filter. The robust solves
  // only need to expose outliers, so they stop at robust_function_tolerance:
  // Ceres treats Huber's linear zone like IRLS, which converges slowly along
  // weak directions (e.g. T_dl vs. the whole map) while outliers remain.
  // The refinement drops the Huber kernel (as ORB-SLAM2 and the authors'
  // code) unless robust_refinement: its observations are all within the
  // filter's bound.
  double max_reprojection_error_px = 4.0;
  // The filter also deletes points whose largest triangulation angle is
  // below this (COLMAP's filter_min_tri_angle): nothing holds their depth,
  // and the solver may send them kilometres away.
  double min_triangulation_angle_deg = 1.5;
  int num_outlier_rounds = 2;
  double robust_function_tolerance = 1e-5;
  bool robust_refinement = false;

  // Trajectory refinement (see the top of this file).
  bool refine_trajectory = false;
  double trajectory_control_interval_s = 1.0;
  // Relative-motion sigma of one control interval: per metre of path plus
  // per second (the floor when standing still).
  double trajectory_drift_m_per_m = 0.01;
  double trajectory_drift_deg_per_m = 0.1;
  double trajectory_drift_m_per_s = 0.002;
  double trajectory_drift_deg_per_s = 0.02;
  // Prior on the first control of every chain but the first.
  double trajectory_chain_prior_sigma_m = 1.0;
  double trajectory_chain_prior_sigma_deg = 5.0;

  // Solver, as COLMAP: DENSE_SCHUR up to max_images_dense_schur images plus
  // trajectory controls, SPARSE_SCHUR up to max_images_sparse_schur if Ceres
  // has a sparse backend, else ITERATIVE_SCHUR + SCHUR_JACOBI; points (and
  // per-image time corrections) are eliminated first. num_threads > 1 is
  // faster but may change the last bits of the result (parallel sums).
  int max_num_iterations = 100;
  double function_tolerance = 1e-7;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  int max_images_dense_schur = 50;
  int max_images_sparse_schur = 1000;
  int num_threads = 1;
  bool show_progress = false;  // Ceres' per-iteration lines on stdout.

  void Check() const;
};

struct DualBundleInput {
  const Trajectory* localization = nullptr;  // world_from_cam0.
  // Documentation clock, for every image of the model.
  std::map<image_t, int64_t> image_timestamps_ns;
  Rigid3d cam0_from_cam2_prior;
  double extrinsic_sigma_m = 0.02;
  double extrinsic_sigma_deg = 2.0;
  // Documentation time + offset = localization time.
  int64_t time_offset_prior_ns = 0;
  double time_offset_sigma_s = 0.1;
  // Start values (default: the priors, zero per-image corrections), e.g. to
  // resume from an earlier run while keeping the original priors.
  std::optional<Rigid3d> cam0_from_cam2_initial;
  std::optional<int64_t> time_offset_initial_ns;
  std::map<image_t, double> image_time_corrections_initial_s;
};

// Residual statistics at one state.
struct DualResidualStats {
  int64_t num_observations = 0;
  double reprojection_rmse_px = 0;
  double reprojection_median_px = 0;
  double reprojection_max_px = 0;
  int64_t num_pose_constraints = 0;
  // |translation| and angle of E_i (camera-centre and orientation
  // differences to the trajectory-implied pose).
  double pose_translation_rms_m = 0;
  double pose_rotation_rms_deg = 0;
  double time_offset_prior_residual_s = 0;  // offset - prior.
  double image_time_correction_rms_s = 0;
  double image_time_correction_max_s = 0;
  double extrinsic_prior_translation_m = 0;  // Of prior^-1 * T_dl.
  double extrinsic_prior_rotation_deg = 0;
  Json ToJson() const;
};

struct DualBundleResult {
  Rigid3d cam0_from_cam2;
  double time_offset_s = 0;  // Documentation time + offset = localization.
  int64_t time_offset_ns = 0;
  std::map<image_t, double> image_time_corrections_s;  // delta_i.
  std::map<image_t, int64_t> localization_times_ns;    // t_i, every image.
  std::optional<Trajectory> refined_trajectory;  // With refine_trajectory.
  // Images whose time lies outside the valid trajectory (no pose constraint
  // in the last solve).
  std::vector<image_t> images_without_pose_constraint;

  DualResidualStats before;  // Before the first solve.
  DualResidualStats after;   // After the last filter.
  double initial_cost = 0;   // Ceres cost at the start of the first solve.
  double final_cost = 0;     // ... at the end of the last one.
  std::vector<int64_t> observations_removed_per_round;
  std::vector<int64_t> points_deleted_per_round;
  int num_solves = 0;
  int num_iterations = 0;                  // Summed over solves.
  std::string termination;                 // Of the last solve.
  std::string linear_solver;               // Of the last solve.
  int num_trajectory_controls = 0;         // In the problem.
  double max_trajectory_correction_m = 0;  // Over all knots.
  double max_trajectory_correction_deg = 0;
  double setup_ms = 0, solve_ms = 0, filter_ms = 0, total_ms = 0;
  Json ToJson() const;
};

// Refines, in place, the model's image poses, points and (per options)
// cameras; removes outlier observations and points. Throws dcslam::Error for
// an empty or inconsistent model, an image without a timestamp, an unknown
// camera or model, invalid sigmas or priors, no image inside the trajectory,
// or a solver failure. Deterministic for num_threads = 1.
DualBundleResult AdjustDualBundle(const DualBundleInput& input,
                                  const DualBundleAdjusterOptions& options,
                                  Reconstruction* model);

// The input checks of AdjustDualBundle (throws dcslam::Error), e.g. to fail
// early before other stages run.
void CheckDualBundleInput(const DualBundleInput& input,
                          const Reconstruction& model);

// The refine_trajectory model (see the top of this file), public for the
// adjuster's tests and for callers that want to inspect it.
class TrajectoryCorrection {
 public:
  // Controls about control_interval_s apart on every chain of valid segments
  // of `trajectory` (which must outlive this). Throws for a trajectory with
  // fewer than two knots or a non-positive interval.
  TrajectoryCorrection(const Trajectory* trajectory, double control_interval_s);

  // One per ValidTrajectorySpans entry, in the same order.
  struct Chain {
    TrajectorySpan span;
    size_t first_control = 0, num_controls = 0;
  };
  const std::vector<Chain>& chains() const { return chains_; }
  size_t NumControls() const { return control_s_.size(); }
  size_t ChainOfControl(size_t k) const { return chain_of_[k]; }
  double ControlTime(size_t k) const { return control_s_[k]; }
  const Rigid3d& OriginalControl(size_t k) const { return original_[k]; }
  // Corrected world_from_cam0 at control k: the optimizer's parameters.
  Rigid3d& control(size_t k) { return controls_[k]; }
  const Rigid3d& control(size_t k) const { return controls_[k]; }

  // Interval k spans controls k and k+1 of one chain; -1 outside chains.
  int FindInterval(double t_rel_s) const;
  TrajectoryControlInterval Interval(size_t k) const;
  double IntervalPathLength(size_t k) const;  // Original path, metres.
  // Corrected pose at t (false outside chains or in a gap).
  bool WorldFromCam0(double t_rel_s, Rigid3d* world_from_cam0) const;
  // A copy of the trajectory with every knot of every chain corrected
  // (isolated knots unchanged), same breaks and max gap.
  Trajectory Apply() const;

 private:
  Rigid3d OriginalAt(int64_t t_ns, const Chain& chain) const;

  const Trajectory* trajectory_;
  std::vector<Chain> chains_;
  std::vector<double> control_s_;
  std::vector<int64_t> control_ns_;
  std::vector<size_t> chain_of_;
  std::vector<Rigid3d> original_;
  std::vector<Rigid3d> controls_;
};

}  // namespace dcslam
