#include "colmap_ext/geometry/rigid3.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/geometry/sim3.h"
#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

Rigid3d RandomPose(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Rigid3d(ExpSO3<double>(Eigen::Vector3d(n(*rng), n(*rng), n(*rng))),
                 Eigen::Vector3d(n(*rng), n(*rng), n(*rng)));
}

TEST(Rigid3, InverseAndComposition) {
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const Rigid3d a_from_b = RandomPose(&rng);
    const Rigid3d b_from_c = RandomPose(&rng);
    const Eigen::Vector3d x(0.3, -1.2, 2.0);
    EXPECT_LT(((a_from_b * b_from_c) * x - a_from_b * (b_from_c * x)).norm(),
              1e-12);
    EXPECT_LT((a_from_b.Inverse() * (a_from_b * x) - x).norm(), 1e-12);
    const Eigen::Matrix4d m = a_from_b.ToMatrix4();
    EXPECT_LT(
        (m.topLeftCorner<3, 3>() * x + m.topRightCorner<3, 1>() - a_from_b * x)
            .norm(),
        1e-12);
    const Rigid3d back = Rigid3dFromMatrix(m);
    EXPECT_LT((back * x - a_from_b * x).norm(), 1e-12);
  }
}

TEST(Rigid3, FromMatrixRejectsNonRotation) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2.0;
  EXPECT_THROW(Rigid3dFromMatrix(m), Error);
  m = Eigen::Matrix4d::Identity();
  m(3, 0) = 1.0;
  EXPECT_THROW(Rigid3dFromMatrix(m), Error);
}

TEST(Rigid3, LogExpRoundTrip) {
  std::mt19937 rng(2);
  for (int i = 0; i < 50; ++i) {
    const Rigid3d pose = RandomPose(&rng);
    const Rigid3d back = ExpSE3<double>(LogSE3(pose));
    EXPECT_LT((back.ToMatrix() - pose.ToMatrix()).norm(), 1e-9);
  }
  // Near identity and near pi.
  const Rigid3d tiny(ExpSO3<double>(Eigen::Vector3d(1e-12, 0, 0)),
                     Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((LogSE3(tiny).head<3>() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-9);
  const Eigen::Vector3d near_pi(0, 0, M_PI - 1e-6);
  EXPECT_NEAR(LogSO3(ExpSO3<double>(near_pi)).norm(), M_PI - 1e-6, 1e-9);
}

TEST(Rigid3, AdjointMapsTangentVectors) {
  std::mt19937 rng(3);
  const Rigid3d t = RandomPose(&rng);
  Vector6d xi;
  xi << 0.1, -0.2, 0.3, 0.05, 0.02, -0.04;
  // T * Exp(xi) * T^-1 == Exp(Ad_T xi).
  const Rigid3d lhs = t * ExpSE3<double>(xi) * t.Inverse();
  const Rigid3d rhs = ExpSE3<double>(Vector6d(Adjoint(t) * xi));
  EXPECT_LT((lhs.ToMatrix() - rhs.ToMatrix()).norm(), 1e-9);
}

TEST(Sim3, InverseAndTransformPose) {
  const Sim3d new_from_old(2.5, ExpSO3<double>(Eigen::Vector3d(0.1, 0.2, 0.3)),
                           Eigen::Vector3d(1, -2, 0.5));
  const Eigen::Vector3d x(0.4, 0.5, -0.6);
  EXPECT_LT((new_from_old.Inverse() * (new_from_old * x) - x).norm(), 1e-12);
  // A camera seeing a world point sees the same (scaled) point after the
  // world changes.
  const Rigid3d cam_from_old(ExpSO3<double>(Eigen::Vector3d(-0.3, 0.1, 0.7)),
                             Eigen::Vector3d(0.2, 0.1, 3.0));
  const Rigid3d cam_from_new =
      TransformCamFromWorld(new_from_old, cam_from_old);
  const Eigen::Vector3d in_cam_old = cam_from_old * x;
  const Eigen::Vector3d in_cam_new = cam_from_new * (new_from_old * x);
  EXPECT_LT((in_cam_new - 2.5 * in_cam_old).norm(), 1e-12);
}

}  // namespace
}  // namespace dcslam
