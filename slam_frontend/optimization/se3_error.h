// The weighted SE3 error the pose residuals share (relative poses, pose
// priors, the dual adjuster's trajectory constraints). Templated for Ceres
// Jets; include only from the .cc files that instantiate autodiff.
#pragma once

#include "colmap_ext/geometry/rigid3.h"

namespace dcslam {

// sqrt_information * [phi; rho] of LogSE3(delta): rotation first, as the
// information matrices are given.
template <typename T>
void WeightedSE3Error(const Rigid3<T>& delta, const Matrix6d& sqrt_information,
                      T* residuals_ptr) {
  const Vector6<T> log = LogSE3(delta);  // [rho; phi]
  Vector6<T> error;
  error << log.template tail<3>(), log.template head<3>();
  Eigen::Map<Vector6<T>> residuals(residuals_ptr);
  residuals = sqrt_information.cast<T>() * error;
}

}  // namespace dcslam
