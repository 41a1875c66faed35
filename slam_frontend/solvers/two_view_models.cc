#include "slam_frontend/solvers/two_view_models.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <limits>

namespace dcslam {
namespace {

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector5d = Eigen::Matrix<double, 5, 1>;

// Hartley normalization: centroid to the origin, mean distance sqrt(2).
bool NormalizingTransform(const std::vector<Eigen::Vector2d>& points,
                          const std::vector<int>& indices, Eigen::Matrix3d* T) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const int i : indices) centroid += points[i];
  centroid /= static_cast<double>(indices.size());
  double mean_distance = 0;
  for (const int i : indices) mean_distance += (points[i] - centroid).norm();
  mean_distance /= static_cast<double>(indices.size());
  if (!(mean_distance > 1e-12) || !std::isfinite(mean_distance)) return false;
  const double s = std::sqrt(2.0) / mean_distance;
  *T << s, 0, -s * centroid.x(), 0, s, -s * centroid.y(), 0, 0, 1;
  return true;
}

Eigen::Vector2d Apply(const Eigen::Matrix3d& T, const Eigen::Vector2d& x) {
  return {T(0, 0) * x.x() + T(0, 2), T(1, 1) * x.y() + T(1, 2)};
}

// Unit null vector of the (symmetric) normal matrix: its eigenvector of the
// smallest eigenvalue. Normal equations are fine on normalized points and
// 9x9 is much cheaper than an SVD of the 2N x 9 design matrix.
Eigen::Matrix3d SmallestEigenMatrix(const Matrix9d& normal) {
  const Eigen::SelfAdjointEigenSolver<Matrix9d> eig(normal);
  const Vector9d v = eig.eigenvectors().col(0);
  Eigen::Matrix3d m;
  m << v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7), v(8);
  return m;
}

Eigen::Matrix3d UnitFrobenius(const Eigen::Matrix3d& m) { return m / m.norm(); }

bool IsFinite(const Eigen::Matrix3d& m) { return m.allFinite(); }

// Squared distance of x to the line l, divided by sigma^2.
inline double LineChi2(const Eigen::Vector3d& l, const Eigen::Vector2d& x,
                       double inv_sigma2) {
  const double num = l.x() * x.x() + l.y() * x.y() + l.z();
  const double den = l.x() * l.x() + l.y() * l.y();
  if (!(den > 0)) return std::numeric_limits<double>::infinity();
  return num * num / den * inv_sigma2;
}

inline double TransferChi2(const Eigen::Matrix3d& H, const Eigen::Vector2d& x,
                           const Eigen::Vector2d& y, double inv_sigma2) {
  const Eigen::Vector3d p = H * x.homogeneous();
  if (!(std::abs(p.z()) > 1e-15))
    return std::numeric_limits<double>::infinity();
  return (p.head<2>() / p.z() - y).squaredNorm() * inv_sigma2;
}

// True once even perfect remaining matches cannot lift the score to
// give_up_below.
inline bool GivesUp(double score, size_t remaining, double give_up_below) {
  return score + static_cast<double>(remaining) * (2 * kChi2TwoDof) <
         give_up_below;
}

Rigid3d MakeMotion(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  return Rigid3d(Eigen::Quaterniond(R).normalized(), t.normalized());
}

}  // namespace

bool EstimateHomography(const std::vector<Eigen::Vector2d>& points1,
                        const std::vector<Eigen::Vector2d>& points2,
                        const std::vector<int>& indices, Eigen::Matrix3d* H) {
  if (indices.size() < 4) return false;
  Eigen::Matrix3d T1, T2;
  if (!NormalizingTransform(points1, indices, &T1) ||
      !NormalizingTransform(points2, indices, &T2)) {
    return false;
  }
  Matrix9d normal = Matrix9d::Zero();
  for (const int i : indices) {
    const Eigen::Vector2d a = Apply(T1, points1[i]);
    const Eigen::Vector2d b = Apply(T2, points2[i]);
    // Two rows of x2 x (H x1) = 0, h row-major.
    Vector9d r1, r2;
    r1 << 0, 0, 0, -a.x(), -a.y(), -1, b.y() * a.x(), b.y() * a.y(), b.y();
    r2 << a.x(), a.y(), 1, 0, 0, 0, -b.x() * a.x(), -b.x() * a.y(), -b.x();
    normal.selfadjointView<Eigen::Lower>().rankUpdate(r1);
    normal.selfadjointView<Eigen::Lower>().rankUpdate(r2);
  }
  normal = normal.selfadjointView<Eigen::Lower>();
  const Eigen::Matrix3d Hn = SmallestEigenMatrix(normal);
  const Eigen::Matrix3d h = T2.inverse() * Hn * T1;
  if (!IsFinite(h) || !(h.norm() > 0)) return false;
  *H = UnitFrobenius(h);
  return true;
}

bool EstimateFundamental(const std::vector<Eigen::Vector2d>& points1,
                         const std::vector<Eigen::Vector2d>& points2,
                         const std::vector<int>& indices, Eigen::Matrix3d* F) {
  if (indices.size() < 8) return false;
  Eigen::Matrix3d T1, T2;
  if (!NormalizingTransform(points1, indices, &T1) ||
      !NormalizingTransform(points2, indices, &T2)) {
    return false;
  }
  auto row = [&](int i) {
    const Eigen::Vector2d a = Apply(T1, points1[i]);
    const Eigen::Vector2d b = Apply(T2, points2[i]);
    Vector9d r;  // x2^T F x1 = 0, f row-major.
    r << b.x() * a.x(), b.x() * a.y(), b.x(), b.y() * a.x(), b.y() * a.y(),
        b.y(), a.x(), a.y(), 1;
    return r;
  };
  Eigen::Matrix3d Fn;
  if (indices.size() == 8) {
    // Minimal sample: the exact null space, by LU (5x faster than the
    // eigen-solver); a sample with a larger null space (e.g. exactly
    // coplanar points) does not determine F.
    Eigen::Matrix<double, 8, 9> design;
    for (int k = 0; k < 8; ++k) design.row(k) = row(indices[k]).transpose();
    const Eigen::FullPivLU<Eigen::Matrix<double, 8, 9>> lu(design);
    if (lu.dimensionOfKernel() != 1) return false;
    const Vector9d v = lu.kernel().col(0).normalized();
    Fn << v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7), v(8);
  } else {
    Matrix9d normal = Matrix9d::Zero();
    for (const int i : indices) {
      normal.selfadjointView<Eigen::Lower>().rankUpdate(row(i));
    }
    normal = normal.selfadjointView<Eigen::Lower>();
    Fn = SmallestEigenMatrix(normal);
  }
  // Closest rank-2 matrix (Frobenius), before denormalizing as Hartley does.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      Fn, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = svd.singularValues();
  s(2) = 0;
  const Eigen::Matrix3d Fn2 =
      svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  const Eigen::Matrix3d f = T2.transpose() * Fn2 * T1;
  if (!IsFinite(f) || !(f.norm() > 0)) return false;
  *F = UnitFrobenius(f);
  return true;
}

namespace {

// ORB-SLAM2's symmetric model score: each view's chi2 (`chi2(i)` returns
// both) is an inlier below `threshold` and adds kChi2TwoDof - chi2 to the
// score; a match is an inlier when both views are. Stops early once the
// score cannot reach give_up_below.
template <typename Chi2Fn>
ModelScore ScoreSymmetric(size_t n, double threshold, Chi2Fn&& chi2,
                          std::vector<char>* inliers, double give_up_below) {
  ModelScore result;
  if (inliers != nullptr) inliers->assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    bool in = true;
    for (const double c : chi2(i)) {
      if (c > threshold) {
        in = false;
      } else {
        result.score += kChi2TwoDof - c;
      }
    }
    if (in) ++result.num_inliers;
    if (inliers != nullptr) (*inliers)[i] = in ? 1 : 0;
    if (GivesUp(result.score, n - i - 1, give_up_below)) {
      result.complete = false;
      break;
    }
  }
  return result;
}

}  // namespace

ModelScore ScoreHomography(const Eigen::Matrix3d& H,
                           const std::vector<Eigen::Vector2d>& points1,
                           const std::vector<Eigen::Vector2d>& points2,
                           double sigma_px, std::vector<char>* inliers,
                           double give_up_below) {
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
  if (!lu.isInvertible()) {
    if (inliers != nullptr) inliers->assign(points1.size(), 0);
    return ModelScore();
  }
  const Eigen::Matrix3d H_inv = lu.inverse();
  const double inv_sigma2 = 1.0 / (sigma_px * sigma_px);
  // Transfer errors into view 2 and back into view 1.
  return ScoreSymmetric(
      points1.size(), kChi2TwoDof,
      [&](size_t i) {
        return std::array<double, 2>{
            TransferChi2(H, points1[i], points2[i], inv_sigma2),
            TransferChi2(H_inv, points2[i], points1[i], inv_sigma2)};
      },
      inliers, give_up_below);
}

ModelScore ScoreFundamental(const Eigen::Matrix3d& F,
                            const std::vector<Eigen::Vector2d>& points1,
                            const std::vector<Eigen::Vector2d>& points2,
                            double sigma_px, std::vector<char>* inliers,
                            double give_up_below) {
  const double inv_sigma2 = 1.0 / (sigma_px * sigma_px);
  const Eigen::Matrix3d Ft = F.transpose();
  // Distance of x2 to the epipolar line F x1, and of x1 to F^T x2.
  return ScoreSymmetric(
      points1.size(), kChi2OneDof,
      [&](size_t i) {
        return std::array<double, 2>{
            LineChi2(F * points1[i].homogeneous(), points2[i], inv_sigma2),
            LineChi2(Ft * points2[i].homogeneous(), points1[i], inv_sigma2)};
      },
      inliers, give_up_below);
}

std::vector<Rigid3d> DecomposeHomography(
    const Eigen::Matrix3d& A, std::vector<Eigen::Vector3d>* normals) {
  if (normals != nullptr) normals->clear();
  std::vector<Rigid3d> motions;
  if (!A.allFinite()) return motions;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  const double s = U.determinant() * V.determinant();
  const double d1 = svd.singularValues()(0);
  const double d2 = svd.singularValues()(1);
  const double d3 = svd.singularValues()(2);
  // Three equal singular values: a rotation, the plane is undetermined.
  // (ORB-SLAM2 also gives up when only two are equal, but the formulas hold
  // there: the translation is along the plane normal, e.g. a descent.)
  if (!(d3 > 0) || d1 / d3 < 1.00001) return motions;

  // In the SVD frame A' = d' R' + t' n'^T with n' = (x1, 0, x3).
  const double d1s = d1 * d1, d2s = d2 * d2, d3s = d3 * d3;
  const double aux1 = std::sqrt((d1s - d2s) / (d1s - d3s));
  const double aux3 = std::sqrt((d2s - d3s) / (d1s - d3s));
  const double x1[4] = {aux1, aux1, -aux1, -aux1};
  const double x3[4] = {aux3, -aux3, aux3, -aux3};
  const double sin_num = std::sqrt((d1s - d2s) * (d2s - d3s));

  auto add = [&](const Eigen::Matrix3d& Rp, const Eigen::Vector3d& tp,
                 const Eigen::Vector3d& np) {
    const Eigen::Matrix3d R = s * U * Rp * V.transpose();
    const Rigid3d motion = MakeMotion(R, U * tp);
    // With two equal singular values the sign pairs coincide.
    for (const Rigid3d& other : motions) {
      if (other.rotation.angularDistance(motion.rotation) < 1e-6 &&
          (other.translation - motion.translation).norm() < 1e-6) {
        return;
      }
    }
    motions.push_back(motion);
    if (normals != nullptr) {
      Eigen::Vector3d n = V * np;
      if (n.z() < 0) n = -n;
      normals->push_back(n);
    }
  };
  // d' = +d2: R' is a rotation about the second axis by theta.
  const double sin_theta = sin_num / ((d1 + d3) * d2);
  const double cos_theta = (d2s + d1 * d3) / ((d1 + d3) * d2);
  const double sign_theta[4] = {1, -1, -1, 1};
  for (int i = 0; i < 4; ++i) {
    const double st = sign_theta[i] * sin_theta;
    Eigen::Matrix3d Rp;
    Rp << cos_theta, 0, -st, 0, 1, 0, st, 0, cos_theta;
    add(Rp, Eigen::Vector3d(x1[i], 0, -x3[i]) * (d1 - d3),
        Eigen::Vector3d(x1[i], 0, x3[i]));
  }
  // d' = -d2: R' is a half turn about the first axis after a rotation by
  // phi about the second.
  const double sin_phi = sin_num / ((d1 - d3) * d2);
  const double cos_phi = (d1 * d3 - d2s) / ((d1 - d3) * d2);
  for (int i = 0; i < 4; ++i) {
    const double sp = sign_theta[i] * sin_phi;
    Eigen::Matrix3d Rp;
    Rp << cos_phi, 0, sp, 0, -1, 0, sp, 0, -cos_phi;
    add(Rp, Eigen::Vector3d(x1[i], 0, x3[i]) * (d1 + d3),
        Eigen::Vector3d(x1[i], 0, x3[i]));
  }
  return motions;
}

std::vector<Rigid3d> DecomposeEssential(const Eigen::Matrix3d& E) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  Eigen::Matrix3d V = svd.matrixV();
  // Flipping the sign of U or V keeps E up to sign and makes R proper.
  if (U.determinant() < 0) U = -U;
  if (V.determinant() < 0) V = -V;
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d R1 = U * W * V.transpose();
  const Eigen::Matrix3d R2 = U * W.transpose() * V.transpose();
  const Eigen::Vector3d t = U.col(2);
  return {MakeMotion(R1, t), MakeMotion(R1, -t), MakeMotion(R2, t),
          MakeMotion(R2, -t)};
}

Eigen::Matrix3d EssentialFromPose(const Rigid3d& cam2_from_cam1) {
  const double norm = cam2_from_cam1.translation.norm();
  if (!(norm > 0)) return Eigen::Matrix3d::Zero();
  return Hat<double>(cam2_from_cam1.translation / norm) *
         cam2_from_cam1.rotation.toRotationMatrix();
}

namespace {

// Pose with rotation increment omega (right, in cam1) and the translation
// moved in the tangent plane spanned by basis (then renormalized).
Rigid3d PerturbPose(const Rigid3d& pose,
                    const Eigen::Matrix<double, 3, 2>& basis,
                    const Vector5d& delta) {
  return Rigid3d(
      (pose.rotation * ExpSO3<double>(Eigen::Vector3d(delta.head<3>())))
          .normalized(),
      (pose.translation + basis * delta.tail<2>()).normalized());
}

// Signed Sampson errors (pixels) of the matches under a pose.
void SampsonResiduals(const Rigid3d& pose, const Eigen::Matrix3d& K1_inv,
                      const Eigen::Matrix3d& K2_inv,
                      const std::vector<Eigen::Vector2d>& points1,
                      const std::vector<Eigen::Vector2d>& points2,
                      const std::vector<int>& indices, Eigen::VectorXd* r) {
  const Eigen::Matrix3d F =
      K2_inv.transpose() * EssentialFromPose(pose) * K1_inv;
  r->resize(static_cast<Eigen::Index>(indices.size()));
  for (size_t k = 0; k < indices.size(); ++k) {
    const Eigen::Vector3d x1 = points1[indices[k]].homogeneous();
    const Eigen::Vector3d x2 = points2[indices[k]].homogeneous();
    const Eigen::Vector3d Fx1 = F * x1;
    const Eigen::Vector3d Ftx2 = F.transpose() * x2;
    const double den =
        Fx1.head<2>().squaredNorm() + Ftx2.head<2>().squaredNorm();
    (*r)(static_cast<Eigen::Index>(k)) =
        den > 0 ? x2.dot(Fx1) / std::sqrt(den) : 0.0;
  }
}

}  // namespace

Rigid3d RefineRelativePose(const Eigen::Matrix3d& K1, const Eigen::Matrix3d& K2,
                           const std::vector<Eigen::Vector2d>& points1,
                           const std::vector<Eigen::Vector2d>& points2,
                           const std::vector<int>& indices,
                           const Rigid3d& cam2_from_cam1, int max_iterations) {
  const Eigen::Matrix3d K1_inv = K1.inverse(), K2_inv = K2.inverse();
  Rigid3d pose = cam2_from_cam1;
  pose.translation.normalize();
  if (indices.size() < 5 || !pose.translation.allFinite()) return pose;
  Eigen::VectorXd r, r_new, r_step;
  SampsonResiduals(pose, K1_inv, K2_inv, points1, points2, indices, &r);
  double cost = r.squaredNorm();
  double lambda = 1e-4;
  Eigen::MatrixXd J(r.size(), 5);
  constexpr double kStep = 1e-7;  // forward differences, radians
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    // Tangent basis of the unit translation.
    const Eigen::Vector3d t = pose.translation;
    const Eigen::Vector3d helper = std::abs(t.x()) < 0.9
                                       ? Eigen::Vector3d::UnitX()
                                       : Eigen::Vector3d::UnitY();
    Eigen::Matrix<double, 3, 2> basis;
    basis.col(0) = t.cross(helper).normalized();
    basis.col(1) = t.cross(basis.col(0));
    for (int j = 0; j < 5; ++j) {
      Vector5d delta = Vector5d::Zero();
      delta(j) = kStep;
      SampsonResiduals(PerturbPose(pose, basis, delta), K1_inv, K2_inv, points1,
                       points2, indices, &r_step);
      J.col(j) = (r_step - r) / kStep;
    }
    Eigen::Matrix<double, 5, 5> A = J.transpose() * J;
    const Vector5d g = J.transpose() * r;
    // Levenberg-Marquardt: retry with more damping until the cost drops.
    bool improved = false;
    for (int attempt = 0; attempt < 5 && !improved; ++attempt) {
      Eigen::Matrix<double, 5, 5> damped = A;
      damped.diagonal() *= 1.0 + lambda;
      const Vector5d delta = -damped.ldlt().solve(g);
      if (!delta.allFinite()) break;
      const Rigid3d candidate = PerturbPose(pose, basis, delta);
      SampsonResiduals(candidate, K1_inv, K2_inv, points1, points2, indices,
                       &r_new);
      const double new_cost = r_new.squaredNorm();
      if (new_cost < cost) {
        improved = true;
        const double gain = cost - new_cost;
        pose = candidate;
        r.swap(r_new);
        cost = new_cost;
        lambda = std::max(1e-8, lambda * 0.1);
        if (gain < 1e-10 * cost) return pose;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return pose;
}

double SampsonErrorSquared(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1,
                           const Eigen::Vector2d& x2) {
  const Eigen::Vector3d Fx1 = F * x1.homogeneous();
  const Eigen::Vector3d Ftx2 = F.transpose() * x2.homogeneous();
  const double num = x2.homogeneous().dot(Fx1);
  const double den = Fx1.head<2>().squaredNorm() + Ftx2.head<2>().squaredNorm();
  if (!(den > 0)) {
    return num == 0 ? 0 : std::numeric_limits<double>::infinity();
  }
  return num * num / den;
}

}  // namespace dcslam
