// Rigid and similarity transforms named a_from_b, as in COLMAP: a point in
// frame b maps to frame a by x_a = a_from_b * x_b. Templated on the scalar so
// the same code runs inside Ceres autodiff (Jets).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <type_traits>

namespace dcslam {

// Value of a scalar that may be a ceres::Jet, without including Ceres.
template <typename T>
inline double ScalarValue(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else {
    return x.a;
  }
}

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vector6 = Eigen::Matrix<T, 6, 1>;
using Vector6d = Vector6<double>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix3x4d = Eigen::Matrix<double, 3, 4>;

template <typename T>
struct Rigid3 {
  Eigen::Quaternion<T> rotation = Eigen::Quaternion<T>::Identity();
  Vector3<T> translation = Vector3<T>::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Quaternion<T>& q, const Vector3<T>& t)
      : rotation(q), translation(t) {}

  Rigid3 Inverse() const {
    const Eigen::Quaternion<T> inv = rotation.conjugate();
    return Rigid3(inv, -(inv * translation));
  }
  Vector3<T> operator*(const Vector3<T>& x) const {
    return rotation * x + translation;
  }
  Rigid3 operator*(const Rigid3& b) const {
    return Rigid3((rotation * b.rotation).normalized(),
                  rotation * b.translation + translation);
  }
  Eigen::Matrix<T, 3, 4> ToMatrix() const {
    Eigen::Matrix<T, 3, 4> m;
    m.template leftCols<3>() = rotation.toRotationMatrix();
    m.col(3) = translation;
    return m;
  }
  Eigen::Matrix<T, 4, 4> ToMatrix4() const {
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
    m.template topRows<3>() = ToMatrix();
    return m;
  }
  template <typename U>
  Rigid3<U> Cast() const {
    return Rigid3<U>(rotation.template cast<U>(),
                     translation.template cast<U>());
  }
};

using Rigid3d = Rigid3<double>;

// Throws dcslam::Error if the 3x3 block is not a rotation (tolerance 1e-6).
Rigid3d Rigid3dFromMatrix(const Eigen::Matrix4d& matrix);
Rigid3d Rigid3dFromMatrix(const Matrix3x4d& matrix);

// Adjoint of SE(3) for tangent vectors ordered [translation; rotation].
Matrix6d Adjoint(const Rigid3d& a_from_b);

// Rotation logarithm/exponential (angle-axis), with a series expansion near
// zero so derivatives stay finite for Jets.
template <typename T>
Vector3<T> LogSO3(const Eigen::Quaternion<T>& q_in) {
  Eigen::Quaternion<T> q = q_in;
  if (ScalarValue(q.w()) < 0.0) q.coeffs() = -q.coeffs();  // Shortest arc.
  const Vector3<T> v = q.vec();
  const T sin_half_sq = v.squaredNorm();
  if (ScalarValue(sin_half_sq) < 1e-20) {
    // theta ~ 2 * v for tiny angles; exact to first order.
    return T(2.0) * v / q.w();
  }
  using std::atan2;
  using std::sqrt;
  const T sin_half = sqrt(sin_half_sq);
  const T theta = T(2.0) * atan2(sin_half, q.w());
  return v * (theta / sin_half);
}

template <typename T>
Eigen::Quaternion<T> ExpSO3(const Vector3<T>& omega) {
  const T theta_sq = omega.squaredNorm();
  T w, k;
  if (ScalarValue(theta_sq) < 1e-20) {
    w = T(1.0);
    k = T(0.5);
  } else {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T theta = sqrt(theta_sq);
    w = cos(theta / T(2.0));
    k = sin(theta / T(2.0)) / theta;
  }
  Eigen::Quaternion<T> q(w, k * omega.x(), k * omega.y(), k * omega.z());
  return q.normalized();
}

// SE(3) log/exp with tangent [rho (translation part); phi (rotation)], the
// convention of Sophus/Barfoot: exp([rho; phi]) = (Exp(phi), J(phi) * rho).
template <typename T>
Eigen::Matrix<T, 3, 3> SO3LeftJacobianInverse(const Vector3<T>& phi);
template <typename T>
Eigen::Matrix<T, 3, 3> SO3LeftJacobian(const Vector3<T>& phi);

template <typename T>
Eigen::Matrix<T, 3, 3> Hat(const Vector3<T>& v) {
  Eigen::Matrix<T, 3, 3> m;
  m << T(0), -v.z(), v.y(), v.z(), T(0), -v.x(), -v.y(), v.x(), T(0);
  return m;
}

template <typename T>
Eigen::Matrix<T, 3, 3> SO3LeftJacobian(const Vector3<T>& phi) {
  const T theta_sq = phi.squaredNorm();
  const Eigen::Matrix<T, 3, 3> W = Hat(phi);
  const Eigen::Matrix<T, 3, 3> I = Eigen::Matrix<T, 3, 3>::Identity();
  if (ScalarValue(theta_sq) < 1e-12) {
    return I + T(0.5) * W + W * W / T(6.0);
  }
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta = sqrt(theta_sq);
  return I + (T(1.0) - cos(theta)) / theta_sq * W +
         (theta - sin(theta)) / (theta_sq * theta) * W * W;
}

template <typename T>
Eigen::Matrix<T, 3, 3> SO3LeftJacobianInverse(const Vector3<T>& phi) {
  const T theta_sq = phi.squaredNorm();
  const Eigen::Matrix<T, 3, 3> W = Hat(phi);
  const Eigen::Matrix<T, 3, 3> I = Eigen::Matrix<T, 3, 3>::Identity();
  if (ScalarValue(theta_sq) < 1e-12) {
    return I - T(0.5) * W + W * W / T(12.0);
  }
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta = sqrt(theta_sq);
  const T half = theta / T(2.0);
  const T cot_term = (T(1.0) - half * cos(half) / sin(half)) / theta_sq;
  return I - T(0.5) * W + cot_term * W * W;
}

template <typename T>
Vector6<T> LogSE3(const Rigid3<T>& pose) {
  const Vector3<T> phi = LogSO3(pose.rotation);
  Vector6<T> xi;
  xi.template head<3>() = SO3LeftJacobianInverse(phi) * pose.translation;
  xi.template tail<3>() = phi;
  return xi;
}

template <typename T>
Rigid3<T> ExpSE3(const Vector6<T>& xi) {
  const Vector3<T> phi = xi.template tail<3>();
  return Rigid3<T>(ExpSO3(phi),
                   SO3LeftJacobian(phi) * Vector3<T>(xi.template head<3>()));
}

// Angle of a rotation in degrees, and the rotation/translation difference
// between two poses, for tests and reports.
double RotationAngleDeg(const Eigen::Quaterniond& q);

}  // namespace dcslam
