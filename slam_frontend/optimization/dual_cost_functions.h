// Cost functions of the dual-camera bundle adjustment (dual_bundle_adjuster.h).
// Functors live only in dual_cost_functions.cc so callers never compile
// Ceres' autodiff templates.
//
// Parameter blocks (COLMAP layout): a rotation is an Eigen quaternion
// (x, y, z, w storage; use ceres::EigenQuaternionManifold), a translation 3
// doubles, a point 3, a camera the model's parameter vector, a time 1.
//
// SE3 residuals are sqrt_information * [phi; rho] of LogSE3 (rigid3.h):
// rotation first, then the SE3-log translation part, as in cost_functions.h.
// LogSO3 takes the shortest arc, so q and -q give the same residual.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/geometry/trajectory.h"
#include "colmap_ext/sensor/models.h"

namespace dcslam {

// diag(1/sigma_rot (x3), 1/sigma_trans (x3)) for the residuals above.
Matrix6d SE3SqrtInformation(double sigma_rotation_rad, double sigma_m);

// COLMAP's ReprojErrorCostFunction, residual = observed - projected (px),
// with the camera model's templated ImgFromCam (distorted COLMAP pixels).
// No cheirality check (as COLMAP): callers drop points behind the camera.
// Parameters: cam_from_world rotation (4), translation (3), point_world (3),
// camera params (CameraModelNumParams(model_id)). Throws dcslam::Error for
// an unknown model.
std::unique_ptr<ceres::CostFunction> CreateCameraReprojectionCost(
    CameraModelId model_id, const Eigen::Vector2d& observed_xy);

// The same with the camera held constant: its parameters are copied into
// the cost, so Jets carry 10 instead of 10 + num_params derivatives.
// Parameters: cam_from_world rotation (4), translation (3), point_world (3).
// Throws for an unknown model or a parameter vector of the wrong size.
std::unique_ptr<ceres::CostFunction> CreateFixedCameraReprojectionCost(
    CameraModelId model_id, const std::vector<double>& camera_params,
    const Eigen::Vector2d& observed_xy);

// A maximal run of valid trajectory segments (no break or gap inside):
// knots first_knot..last_knot, first_knot < last_knot.
struct TrajectorySpan {
  size_t first_knot = 0;
  size_t last_knot = 0;
};
// All spans of a trajectory in time order.
std::vector<TrajectorySpan> ValidTrajectorySpans(const Trajectory& trajectory);

// Pose constraint of the paper: with t = base_time_s + offset + correction
// (localization clock, Trajectory relative seconds), X_l(t) the trajectory's
// world_from_cam0 at t, and T_dl = cam0_from_cam2,
//   E = cam2_from_world * X_l(t) * T_dl   (identity when consistent),
//   residual = sqrt_information * [phi; rho] of LogSE3(E).
// d/dt is exact within a trajectory segment (autodiff through
// Trajectory::InterpolateAt). The constraint belongs to `span` (the one
// holding the image's initial time): beyond the span's ends X_l(t) is the end
// segment extrapolated, so a solver step across a break, gap or the
// trajectory's end stays smooth instead of failing (callers re-check the
// times after solving). `localization` must outlive the cost.
// Parameters: cam2_from_world rotation (4), translation (3); cam0_from_cam2
// rotation (4), translation (3); time offset (1); image time correction (1),
// both in seconds.
std::unique_ptr<ceres::CostFunction> CreateTrajectoryPoseCost(
    const Trajectory* localization, const TrajectorySpan& span,
    double base_time_s, const Matrix6d& sqrt_information);

// One interval [t0_s, t1_s] (relative seconds) of the trajectory correction
// used by refine_trajectory, with the original trajectory's poses at its
// ends. Control poses are corrected world_from_cam0 at t0_s and t1_s.
struct TrajectoryControlInterval {
  double t0_s = 0.0;
  double t1_s = 1.0;
  Rigid3d world_from_cam0_t0;  // Original trajectory at t0_s.
  Rigid3d world_from_cam0_t1;  // ... and at t1_s.
};

// The corrected localization pose at t: each control pose carries the
// original pose at t rigidly along (control * original(t_end)^-1 *
// original(t)), and the two predictions are blended by alpha = (t - t0) /
// (t1 - t0): SLERP of the rotation, linear in the position. Blending two
// nearby poses (instead of two world-frame corrections) keeps it independent
// of the world origin. With controls equal to the original poses the result
// is the original pose.
Rigid3d CorrectedWorldFromCam0(const TrajectoryControlInterval& interval,
                               const Rigid3d& world_from_control0,
                               const Rigid3d& world_from_control1,
                               double t_rel_s,
                               const Rigid3d& original_world_from_cam0);

// CreateTrajectoryPoseCost with X_l(t) replaced by CorrectedWorldFromCam0
// (alpha extrapolates beyond the interval).
// Parameters: as CreateTrajectoryPoseCost, then world_from_cam0 of control 0
// rotation (4), translation (3), and of control 1 rotation (4),
// translation (3).
std::unique_ptr<ceres::CostFunction> CreateCorrectedTrajectoryPoseCost(
    const Trajectory* localization, const TrajectorySpan& span,
    double base_time_s, const TrajectoryControlInterval& interval,
    const Matrix6d& sqrt_information);

// Relative motion between consecutive control poses, keeping the stereo's
// own: with M = measured a_from_b (original world_from_a^-1 *
// world_from_b), residual = sqrt_information * [phi; rho] of
// LogSE3(M^-1 * world_from_a^-1 * world_from_b), in the body frame of b.
// Parameters: world_from_a rotation (4), translation (3), world_from_b
// rotation (4), translation (3).
std::unique_ptr<ceres::CostFunction> CreateControlRelativeMotionCost(
    const Rigid3d& a_from_b, const Matrix6d& sqrt_information);

// Scalar prior: residual = (x - prior) / sigma. Parameters: x (1).
std::unique_ptr<ceres::CostFunction> CreateScalarPriorCost(double prior,
                                                           double sigma);

}  // namespace dcslam
