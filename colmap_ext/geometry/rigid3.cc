#include "colmap_ext/geometry/rigid3.h"

#include "colmap_ext/geometry/sim3.h"
#include "colmap_ext/util/check.h"

namespace dcslam {

namespace {
Rigid3d FromRotationAndTranslation(const Eigen::Matrix3d& r,
                                   const Eigen::Vector3d& t) {
  const double orth_error =
      (r * r.transpose() - Eigen::Matrix3d::Identity()).norm();
  DCSLAM_CHECK(orth_error < 1e-6 && r.determinant() > 0,
               "matrix is not a rigid transform (rotation block has "
               "orthogonality error "
                   << orth_error << ", determinant " << r.determinant() << ")");
  // Re-orthonormalize so small input rounding does not accumulate.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d r_clean = svd.matrixU() * svd.matrixV().transpose();
  return Rigid3d(Eigen::Quaterniond(r_clean).normalized(), t);
}
}  // namespace

Rigid3d Rigid3dFromMatrix(const Eigen::Matrix4d& m) {
  DCSLAM_CHECK((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() < 1e-9,
               "4x4 transform must have a last row of 0 0 0 1");
  return FromRotationAndTranslation(m.topLeftCorner<3, 3>(),
                                    m.topRightCorner<3, 1>());
}

Rigid3d Rigid3dFromMatrix(const Matrix3x4d& m) {
  return FromRotationAndTranslation(m.leftCols<3>(), m.col(3));
}

Matrix6d Adjoint(const Rigid3d& a_from_b) {
  const Eigen::Matrix3d r = a_from_b.rotation.toRotationMatrix();
  Matrix6d adj = Matrix6d::Zero();
  adj.topLeftCorner<3, 3>() = r;
  adj.topRightCorner<3, 3>() = Hat<double>(a_from_b.translation) * r;
  adj.bottomRightCorner<3, 3>() = r;
  return adj;
}

double RotationAngleDeg(const Eigen::Quaterniond& q) {
  return LogSO3<double>(q.normalized()).norm() * 180.0 / M_PI;
}

Sim3d Sim3d::Inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return Sim3d(1.0 / scale, inv, -(inv * translation) / scale);
}

Sim3d Sim3d::operator*(const Sim3d& b) const {
  return Sim3d(scale * b.scale, (rotation * b.rotation).normalized(),
               scale * (rotation * b.translation) + translation);
}

Matrix3x4d Sim3d::ToMatrix() const {
  Matrix3x4d m;
  m.leftCols<3>() = scale * rotation.toRotationMatrix();
  m.col(3) = translation;
  return m;
}

Rigid3d TransformCamFromWorld(const Sim3d& new_from_old,
                              const Rigid3d& cam_from_old) {
  // x_cam = R_c (x_old) + t_c, x_old = (R_s^T (x_new - t_s)) / s; the camera
  // frame is metric in the new world, so its translation scales by s.
  const Eigen::Quaterniond rotation =
      (cam_from_old.rotation * new_from_old.rotation.conjugate()).normalized();
  const Eigen::Vector3d translation =
      new_from_old.scale * cam_from_old.translation -
      rotation * new_from_old.translation;
  return Rigid3d(rotation, translation);
}

}  // namespace dcslam
