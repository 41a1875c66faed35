// Factories for the Ceres cost functions of the SLAM optimizers. The functors
// live only in cost_functions.cc so the optimizers (and their callers) never
// compile Ceres' autodiff templates. The pose-only reprojection (tracking,
// every frame) has an analytic Jacobian; the others use autodiff.
//
// Parameter blocks follow COLMAP: a pose is cam_from_world as an Eigen
// quaternion (x, y, z, w storage; use ceres::EigenQuaternionManifold) plus a
// translation (3); a landmark is a world point (3).
//
// Reprojection residual (2 mono / 3 stereo entries):
//   sqrt(inv_sigma2) * (uv - project(X_cam)),  and for stereo additionally
//   sqrt(inv_sigma2) * (u_right - (u - fx * baseline / z)),
// so its squared norm is ORB-SLAM's chi2. The factory picks mono or stereo
// from obs.IsStereo().
#pragma once

#include <ceres/cost_function.h>

#include <memory>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/optimization/observation.h"
#include "slam_frontend/optimization/stereo_camera.h"

namespace dcslam {

// Number of residuals of an observation's reprojection cost (2 or 3).
inline int NumReprojectionResiduals(const Observation& obs) {
  return obs.IsStereo() ? 3 : 2;
}

// Parameters: cam_from_world rotation (4), translation (3), point_world (3).
std::unique_ptr<ceres::CostFunction> CreateReprojectionCost(
    const StereoCamera& camera, const Observation& obs);

// Landmark held constant (pose-only optimisation, fixed map points);
// analytic Jacobian. Parameters: cam_from_world rotation (4), translation (3).
std::unique_ptr<ceres::CostFunction> CreatePoseReprojectionCost(
    const StereoCamera& camera, const Observation& obs,
    const Eigen::Vector3d& point_world);

// Pose held constant (fixed keyframes in local BA): smaller Jets than
// setting the pose blocks constant. Parameters: point_world (3).
std::unique_ptr<ceres::CostFunction> CreatePointReprojectionCost(
    const StereoCamera& camera, const Observation& obs,
    const Rigid3d& cam_from_world);

// Relative-pose (SE3) residual shared by bundle adjustment and the pose
// graph. With delta = measured_b_from_a^-1 * (cam_b_from_world *
// world_from_cam_a) and [rho; phi] = LogSE3(delta) (rigid3.h),
//   residual = sqrt_information * [phi; rho]   (rotation first, then
//   translation; rho is the SE3-log translation part, J(phi)^-1 * t).
// LogSO3 takes the shortest arc, so q and -q give the same residual.
// Parameters: cam_a_from_world rotation (4), translation (3),
//             cam_b_from_world rotation (4), translation (3).
std::unique_ptr<ceres::CostFunction> CreateRelativePoseCost(
    const Rigid3d& b_from_a, const Matrix6d& sqrt_information);

// Absolute pose prior (e.g. a trajectory-predicted pose fixing monocular
// scale and gauge). With delta = prior_cam_from_world^-1 * cam_from_world and
// [rho; phi] = LogSE3(delta), residual = sqrt_information * [phi; rho], the
// same conventions as CreateRelativePoseCost; q and -q give the same residual.
// Parameters: cam_from_world rotation (4), translation (3).
std::unique_ptr<ceres::CostFunction> CreatePosePriorCost(
    const Rigid3d& prior_cam_from_world, const Matrix6d& sqrt_information);

}  // namespace dcslam
