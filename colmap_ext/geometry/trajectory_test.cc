#include "colmap_ext/geometry/trajectory.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

// A camera walking along x while yawing: knots every 1/60 s.
Trajectory MakeTrajectory(int64_t max_gap_ns = 0) {
  Trajectory traj(max_gap_ns);
  const int64_t t0 = 1700000000000000000;
  for (int i = 0; i < 61; ++i) {
    const double t = i / 60.0;
    const Rigid3d pose(ExpSO3<double>(Eigen::Vector3d(0.1 * t, 0, 0.8 * t)),
                       Eigen::Vector3d(0.5 * t, 0.1 * t * t, 1.0));
    traj.Add(t0 + static_cast<int64_t>(i) * 16666667, pose);
  }
  return traj;
}

TEST(Trajectory, KnotsAreExact) {
  const Trajectory traj = MakeTrajectory();
  for (const TimedPose& knot : traj.knots()) {
    Rigid3d pose;
    ASSERT_TRUE(traj.Interpolate(knot.timestamp_ns, &pose));
    EXPECT_EQ(pose.translation, knot.world_from_cam.translation);
    EXPECT_EQ(pose.rotation.coeffs(), knot.world_from_cam.rotation.coeffs());
  }
}

TEST(Trajectory, MidpointInterpolation) {
  Trajectory traj;
  traj.Add(0,
           Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0)));
  traj.Add(2000000000, Rigid3d(ExpSO3<double>(Eigen::Vector3d(0, 0, M_PI / 2)),
                               Eigen::Vector3d(2, 4, 0)));
  Rigid3d mid;
  ASSERT_TRUE(traj.Interpolate(1000000000, &mid));
  EXPECT_LT((mid.translation - Eigen::Vector3d(1, 2, 0)).norm(), 1e-12);
  EXPECT_NEAR(RotationAngleDeg(mid.rotation), 45.0, 1e-9);
}

TEST(Trajectory, OutsideAndGapsFail) {
  Trajectory traj(100000000);  // 0.1 s max gap.
  traj.Add(0, Rigid3d());
  traj.Add(50000000, Rigid3d());
  traj.Add(500000000, Rigid3d());  // Gap of 0.45 s: a lost span.
  traj.Add(550000000, Rigid3d(), /*break_before=*/true);
  Rigid3d pose;
  EXPECT_TRUE(traj.Interpolate(25000000, &pose));
  EXPECT_FALSE(traj.Interpolate(200000000, &pose));
  EXPECT_FALSE(traj.Interpolate(520000000, &pose));
  EXPECT_FALSE(traj.Interpolate(-1, &pose));
  EXPECT_FALSE(traj.Interpolate(550000001, &pose));
  EXPECT_THROW(traj.Add(550000000, Rigid3d()), Error);
}

TEST(Trajectory, JetDerivativeMatchesNumericAndAnalytic) {
  const Trajectory traj = MakeTrajectory();
  using Jet = ceres::Jet<double, 1>;
  // Times away from knots, where the derivative is continuous.
  for (double t : {0.1234, 0.509, 0.777}) {
    Rigid3<Jet> pose_jet;
    ASSERT_TRUE(traj.InterpolateAt(Jet(t, 0), &pose_jet));
    const double h = 1e-7;
    Rigid3d plus, minus, pose;
    ASSERT_TRUE(traj.InterpolateAt(t + h, &plus));
    ASSERT_TRUE(traj.InterpolateAt(t - h, &minus));
    for (int k = 0; k < 3; ++k) {
      const double numeric =
          (plus.translation[k] - minus.translation[k]) / (2 * h);
      EXPECT_NEAR(pose_jet.translation[k].v[0], numeric, 1e-6);
    }
    for (int k = 0; k < 4; ++k) {
      const double numeric =
          (plus.rotation.coeffs()[k] - minus.rotation.coeffs()[k]) / (2 * h);
      EXPECT_NEAR(pose_jet.rotation.coeffs()[k].v[0], numeric, 1e-6);
    }
    Eigen::Vector3d v, w;
    ASSERT_TRUE(traj.InterpolateWithDerivative(t, &pose, &v, &w));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(v[k], pose_jet.translation[k].v[0], 1e-9);
    }
    // Body angular velocity from the numeric rotation derivative.
    const Eigen::Vector3d w_numeric =
        LogSO3<double>(minus.rotation.conjugate() * plus.rotation) / (2 * h);
    EXPECT_LT((w - w_numeric).norm(), 1e-5);
    // Close to the true generating rates (0.1, 0, 0.8) rad/s.
    EXPECT_LT((w - Eigen::Vector3d(0.1, 0, 0.8)).norm(), 1e-3);
  }
}

TEST(Trajectory, UpdatePoseChangesNeighbouringSegments) {
  Trajectory traj;
  traj.Add(0, Rigid3d());
  traj.Add(1000000000, Rigid3d());
  traj.UpdatePose(
      1, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0)));
  Rigid3d mid;
  ASSERT_TRUE(traj.Interpolate(500000000, &mid));
  EXPECT_NEAR(mid.translation.x(), 0.5, 1e-12);
}

}  // namespace
}  // namespace dcslam
