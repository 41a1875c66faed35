#pragma once

#include "colmap_ext/geometry/rigid3.h"

namespace dcslam {

// x_a = scale * (rotation * x_b) + translation.
struct Sim3d {
  double scale = 1.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Sim3d() = default;
  Sim3d(double s, const Eigen::Quaterniond& q, const Eigen::Vector3d& t)
      : scale(s), rotation(q), translation(t) {}
  explicit Sim3d(const Rigid3d& rigid)
      : scale(1.0), rotation(rigid.rotation), translation(rigid.translation) {}

  Sim3d Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
    return scale * (rotation * x) + translation;
  }
  Sim3d operator*(const Sim3d& b) const;
  Matrix3x4d ToMatrix() const;
};

// Re-expresses a camera pose when the world frame changes by
// new_from_old (COLMAP's TransformPose): the returned pose is
// cam_from_new_world, with the camera's metric scale following the world.
Rigid3d TransformCamFromWorld(const Sim3d& new_from_old,
                              const Rigid3d& cam_from_old);

}  // namespace dcslam
