// GeometryFromPoses (COLMAP two_view_geometries) and TriangulatePoint.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "colmap_ext/util/check.h"
#include "slam_frontend/solvers/two_view.h"
#include "slam_frontend/solvers/two_view_models.h"

namespace dcslam {
namespace {

constexpr TwoViewCamera kCamera1{900.0, 905.0, 641.3, 358.7};
constexpr TwoViewCamera kCamera2{1210.0, 1195.0, 700.2, 400.9};

Eigen::Matrix3d K(const TwoViewCamera& c) {
  Eigen::Matrix3d k;
  k << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return k;
}

Eigen::Vector2d Project(const TwoViewCamera& c, const Eigen::Vector3d& p) {
  return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

struct PosePair {
  Rigid3d cam1_from_world, cam2_from_world;
  std::vector<Eigen::Vector3d> points_world;
  std::vector<Eigen::Vector2d> points1, points2;
};

// Two cameras 0.4 m apart looking at points 2-6 m in front of camera 1.
PosePair MakePosePair(int num_points, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  PosePair pair;
  pair.cam1_from_world =
      Rigid3d(ExpSO3<double>(Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 2.0)),
              Eigen::Vector3d(u(rng), u(rng), u(rng)));
  const Rigid3d cam2_from_cam1(
      ExpSO3<double>(Eigen::Vector3d(0.05 * u(rng), 0.1, 0.05 * u(rng))),
      Eigen::Vector3d(-0.4, 0.05 * u(rng), 0.05 * u(rng)));
  pair.cam2_from_world = cam2_from_cam1 * pair.cam1_from_world;
  const Rigid3d world_from_cam1 = pair.cam1_from_world.Inverse();
  while (static_cast<int>(pair.points1.size()) < num_points) {
    const double depth = 4.0 + 2.0 * u(rng);
    const Eigen::Vector3d p1(depth * 0.6 * u(rng), depth * 0.4 * u(rng), depth);
    const Eigen::Vector3d p2 = cam2_from_cam1 * p1;
    if (p2.z() <= 0.5) continue;
    pair.points_world.push_back(world_from_cam1 * p1);
    pair.points1.push_back(Project(kCamera1, p1));
    pair.points2.push_back(Project(kCamera2, p2));
  }
  return pair;
}

double ProjectiveDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Matrix3d an = a / a.norm(), bn = b / b.norm();
  return std::min((an - bn).norm(), (an + bn).norm());
}

TEST(GeometryFromPoses, ExactMatchesSatisfyTheEpipolarConstraint) {
  const PosePair pair = MakePosePair(200, 1);
  const RelativeGeometry g =
      GeometryFromPoses(kCamera1, kCamera2, pair.cam1_from_world,
                        pair.cam2_from_world, pair.points1, pair.points2, 1.0);
  // cam2_from_cam1 = cam2_from_world * world_from_cam1.
  for (const Eigen::Vector3d& x : pair.points_world) {
    EXPECT_LT((g.cam2_from_cam1 * (pair.cam1_from_world * x) -
               pair.cam2_from_world * x)
                  .norm(),
              1e-12);
  }
  EXPECT_NEAR(g.F.norm(), 1.0, 1e-12);
  EXPECT_LT((g.E - EssentialFromPose(g.cam2_from_cam1)).norm(), 1e-12);
  // F ~ K2^-T E K1^-1 with the principal points as given (COLMAP pixels).
  EXPECT_LT(
      ProjectiveDistance(K(kCamera2).transpose() * g.F * K(kCamera1), g.E),
      1e-12);
  double max_algebraic = 0, max_sampson = 0, max_normalized = 0;
  for (size_t i = 0; i < pair.points1.size(); ++i) {
    const Eigen::Vector3d x1 = pair.points1[i].homogeneous();
    const Eigen::Vector3d x2 = pair.points2[i].homogeneous();
    max_algebraic = std::max(
        max_algebraic, std::abs(x2.dot(g.F * x1)) / (x1.norm() * x2.norm()));
    max_sampson =
        std::max(max_sampson,
                 SampsonErrorSquared(g.F, pair.points1[i], pair.points2[i]));
    const Eigen::Vector3d n1 = K(kCamera1).inverse() * x1;
    const Eigen::Vector3d n2 = K(kCamera2).inverse() * x2;
    max_normalized = std::max(max_normalized, std::abs(n2.dot(g.E * n1)));
  }
  std::printf(
      "max |x2^T F x1| / |x1||x2| %.1e, Sampson %.1e px, "
      "|n2^T E n1| %.1e\n",
      max_algebraic, std::sqrt(max_sampson), max_normalized);
  EXPECT_LT(max_algebraic, 1e-14);
  EXPECT_LT(std::sqrt(max_sampson), 1e-8);
  EXPECT_LT(max_normalized, 1e-12);
  EXPECT_EQ(g.num_inliers, 200);
}

TEST(GeometryFromPoses, SampsonInliersAreExactlyTheUnplantedMatches) {
  PosePair pair = MakePosePair(500, 2);
  const RelativeGeometry truth =
      GeometryFromPoses(kCamera1, kCamera2, pair.cam1_from_world,
                        pair.cam2_from_world, pair.points1, pair.points2, 1.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<char> planted(pair.points1.size(), 0);
  for (size_t i = 0; i < pair.points1.size(); ++i) {
    const Eigen::Vector3d l = truth.F * pair.points1[i].homogeneous();
    const Eigen::Vector2d normal = l.head<2>().normalized();
    const Eigen::Vector2d along(-normal.y(), normal.x());
    if (i % 4 == 0) {
      // Across the epipolar line by 8-30 px: Sampson > 2 px.
      planted[i] = 1;
      pair.points2[i] += (8 + 22 * u(rng)) * (u(rng) < 0.5 ? -1 : 1) * normal;
    } else {
      // Along the line by up to 20 px and across by up to 1 px.
      pair.points2[i] +=
          20 * (u(rng) - 0.5) * along + 2 * (u(rng) - 0.5) * normal;
    }
  }
  const RelativeGeometry g =
      GeometryFromPoses(kCamera1, kCamera2, pair.cam1_from_world,
                        pair.cam2_from_world, pair.points1, pair.points2, 2.0);
  int num_planted = 0;
  for (size_t i = 0; i < planted.size(); ++i) {
    EXPECT_EQ(g.inliers[i], !planted[i]) << i;
    num_planted += planted[i];
  }
  EXPECT_EQ(g.num_inliers, static_cast<int>(planted.size()) - num_planted);
}

TEST(GeometryFromPoses, BadInputThrows) {
  const PosePair pair = MakePosePair(10, 4);
  EXPECT_THROW(
      GeometryFromPoses(kCamera1, kCamera2, pair.cam1_from_world,
                        pair.cam1_from_world, pair.points1, pair.points2, 1.0),
      Error);  // same centre: E undefined
  std::vector<Eigen::Vector2d> shorter = pair.points2;
  shorter.pop_back();
  EXPECT_THROW(
      GeometryFromPoses(kCamera1, kCamera2, pair.cam1_from_world,
                        pair.cam2_from_world, pair.points1, shorter, 1.0),
      Error);
  EXPECT_THROW(
      GeometryFromPoses(kCamera1, kCamera2, pair.cam1_from_world,
                        pair.cam2_from_world, pair.points1, pair.points2, 0.0),
      Error);
  TwoViewCamera bad = kCamera2;
  bad.fy = -1;
  EXPECT_THROW(
      GeometryFromPoses(kCamera1, bad, pair.cam1_from_world,
                        pair.cam2_from_world, pair.points1, pair.points2, 1.0),
      Error);
}

Eigen::Vector2d Normalized(const TwoViewCamera& c, const Eigen::Vector2d& x) {
  return {(x.x() - c.cx) / c.fx, (x.y() - c.cy) / c.fy};
}

TEST(TriangulatePoint, RecoversTruthAndRejectsPointsBehind) {
  const PosePair pair = MakePosePair(300, 5);
  std::mt19937_64 rng(6);
  std::normal_distribution<double> noise(0, 0.5);
  double max_exact = 0, sum_noisy = 0;
  for (size_t i = 0; i < pair.points1.size(); ++i) {
    const Eigen::Vector3d& truth = pair.points_world[i];
    Eigen::Vector3d point;
    ASSERT_TRUE(TriangulatePoint(pair.cam1_from_world, pair.cam2_from_world,
                                 Normalized(kCamera1, pair.points1[i]),
                                 Normalized(kCamera2, pair.points2[i]),
                                 &point));
    max_exact = std::max(max_exact, (point - truth).norm());
    const Eigen::Vector2d n1 = Normalized(
        kCamera1, pair.points1[i] + Eigen::Vector2d(noise(rng), noise(rng)));
    const Eigen::Vector2d n2 = Normalized(
        kCamera2, pair.points2[i] + Eigen::Vector2d(noise(rng), noise(rng)));
    ASSERT_TRUE(TriangulatePoint(pair.cam1_from_world, pair.cam2_from_world, n1,
                                 n2, &point));
    sum_noisy += (point - truth).norm() / (pair.cam1_from_world * truth).norm();
  }
  const double mean_noisy = sum_noisy / pair.points1.size();
  std::printf(
      "triangulation error: exact max %.1e m, 0.5 px noise mean %.2e "
      "(relative to depth)\n",
      max_exact, mean_noisy);
  EXPECT_LT(max_exact, 1e-9);
  // Depth std ~ z / (f * b / z) * 0.7 px ~ 5 m / 90 px * 0.7: ~4%.
  EXPECT_LT(mean_noisy, 0.05);

  // A point behind both cameras projects to the same normalized
  // coordinates as its mirror in front; the DLT finds it behind.
  const Eigen::Vector3d behind_cam1(0.5, -0.2, -3.0);
  const Eigen::Vector3d world = pair.cam1_from_world.Inverse() * behind_cam1;
  const Eigen::Vector3d p2 = pair.cam2_from_world * world;
  Eigen::Vector3d point(7, 7, 7);
  EXPECT_FALSE(TriangulatePoint(pair.cam1_from_world, pair.cam2_from_world,
                                behind_cam1.hnormalized(), p2.hnormalized(),
                                &point));
  EXPECT_EQ(point, Eigen::Vector3d(7, 7, 7));  // unchanged
  // Parallel rays under a pure translation: a point at infinity.
  const Rigid3d cam2_from_world(Eigen::Quaterniond::Identity(),
                                Eigen::Vector3d(-1, 0, 0));
  EXPECT_FALSE(TriangulatePoint(Rigid3d(), cam2_from_world, {0.1, 0.2},
                                {0.1, 0.2}, &point));
}

}  // namespace
}  // namespace dcslam
