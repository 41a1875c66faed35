#include "slam_frontend/documentation/trajectory_prior.h"

#include <gtest/gtest.h>

namespace dcslam {
namespace {

// cam0 moves along +x at 1 m/s, turning about z by 0.1 rad/s.
Trajectory StraightTrajectory(int64_t lost_from_ns, int64_t lost_to_ns) {
  Trajectory trajectory;
  bool gap = false;
  for (int64_t i = 0; i <= 100; ++i) {
    const int64_t t = i * 100000000;  // 10 Hz.
    if (t > lost_from_ns && t < lost_to_ns) {
      gap = true;
      continue;
    }
    const double s = t * 1e-9;
    Rigid3d world_from_cam0(Eigen::Quaterniond(Eigen::AngleAxisd(
                                0.1 * s, Eigen::Vector3d::UnitZ())),
                            Eigen::Vector3d(s, 0, 0));
    trajectory.Add(t, world_from_cam0, gap);
    gap = false;
  }
  return trajectory;
}

TEST(TrajectoryPrior, PredictsTheDocumentationPose) {
  const Trajectory trajectory = StraightTrajectory(-1, -1);
  const Rigid3d cam0_from_cam2(
      Eigen::Quaterniond(Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitX())),
      Eigen::Vector3d(0.05, -0.1, 0.02));
  const int64_t offset = 300000000;  // doc + 0.3 s = localization time.
  const TrajectoryPrior prior(&trajectory, cam0_from_cam2, offset);
  Rigid3d world_from_cam2;
  ASSERT_TRUE(prior.WorldFromDoc(2000000000, &world_from_cam2));
  Rigid3d world_from_cam0;
  ASSERT_TRUE(trajectory.Interpolate(2300000000, &world_from_cam0));
  const Rigid3d expected = world_from_cam0 * cam0_from_cam2;
  EXPECT_LT((world_from_cam2.translation - expected.translation).norm(), 1e-12);
  EXPECT_LT(world_from_cam2.rotation.angularDistance(expected.rotation), 1e-12);
  Rigid3d cam2_from_world;
  ASSERT_TRUE(prior.DocFromWorld(2000000000, &cam2_from_world));
  EXPECT_LT((cam2_from_world * world_from_cam2.translation).norm(), 1e-12);
  // Past the trajectory's end (9.7 s + 0.3 s = 10 s is its last knot).
  EXPECT_TRUE(prior.WorldFromDoc(9700000000, &world_from_cam2));
  EXPECT_FALSE(prior.WorldFromDoc(9800000000, &world_from_cam2));
}

TEST(TrajectoryPrior, TravelledDistanceFollowsThePath) {
  const Trajectory trajectory = StraightTrajectory(-1, -1);
  // With the camera at the origin of cam0 the distance is the path length.
  const TrajectoryPrior prior(&trajectory, Rigid3d(), 0);
  double distance = 0;
  ASSERT_TRUE(prior.TravelledDistance(1000000000, 3500000000, &distance));
  EXPECT_NEAR(distance, 2.5, 1e-9);
  // A lever arm on the outside of the turn (cam0 turns left) travels
  // further: |v + w x r| = 1 + 0.1 * 1 m/s.
  const TrajectoryPrior lever(
      &trajectory,
      Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, -1, 0)), 0);
  ASSERT_TRUE(lever.TravelledDistance(1000000000, 3500000000, &distance));
  EXPECT_NEAR(distance, 2.5 * 1.1, 0.01);
}

TEST(TrajectoryPrior, LostSpansHaveNoPrediction) {
  const Trajectory trajectory = StraightTrajectory(3000000000, 4000000000);
  const TrajectoryPrior prior(&trajectory, Rigid3d(), 0);
  Rigid3d pose;
  EXPECT_TRUE(prior.WorldFromDoc(2500000000, &pose));
  EXPECT_FALSE(prior.WorldFromDoc(3500000000, &pose));
  double distance = 0;
  EXPECT_FALSE(prior.TravelledDistance(2000000000, 5000000000, &distance));
  EXPECT_TRUE(prior.TravelledDistance(4000000000, 5000000000, &distance));
}

}  // namespace
}  // namespace dcslam
