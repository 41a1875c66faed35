#include "slam_frontend/solvers/two_view_models.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <numeric>

#include "slam_frontend/solvers/two_view_test_scene.h"

namespace dcslam {
namespace {

using two_view_test::MakeScene;
using two_view_test::Scene;
using two_view_test::SceneOptions;

Eigen::Matrix3d K(const TwoViewCamera& c) {
  Eigen::Matrix3d k;
  k << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return k;
}

// Distance of two matrices up to scale and sign.
double ProjectiveDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Matrix3d an = a / a.norm(), bn = b / b.norm();
  return std::min((an - bn).norm(), (an + bn).norm());
}

// The ground plane in cam1: n^T X = d with d > 0.
void GroundPlane(const Scene& scene, Eigen::Vector3d* n, double* d) {
  const Rigid3d world_from_cam1 = scene.cam1_from_world.Inverse();
  const Eigen::Vector3d r =
      world_from_cam1.rotation.toRotationMatrix().row(2).transpose();
  *n = -r;
  *d = world_from_cam1.translation.z();
}

Eigen::Matrix3d TrueCalibratedHomography(const Scene& scene) {
  Eigen::Vector3d n;
  double d;
  GroundPlane(scene, &n, &d);
  return scene.cam2_from_cam1.rotation.toRotationMatrix() +
         scene.cam2_from_cam1.translation * n.transpose() / d;
}

Eigen::Matrix3d TrueFundamental(const Scene& scene) {
  const Eigen::Matrix3d k_inv = K(scene.camera).inverse();
  return k_inv.transpose() * EssentialFromPose(scene.cam2_from_cam1) * k_inv;
}

std::vector<int> AllIndices(size_t n) {
  std::vector<int> indices(n);
  std::iota(indices.begin(), indices.end(), 0);
  return indices;
}

// Index of the motion closest to the truth (rotation + translation angle).
double BestMotionError(const std::vector<Rigid3d>& motions,
                       const Rigid3d& truth, size_t* best) {
  double best_error = 1e9;
  for (size_t i = 0; i < motions.size(); ++i) {
    const double rot =
        RotationAngleDeg(motions[i].rotation * truth.rotation.inverse());
    const Eigen::Vector3d a = motions[i].translation;
    const Eigen::Vector3d b = truth.translation;
    const double err =
        rot + std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
    if (err < best_error) {
      best_error = err;
      *best = i;
    }
  }
  return best_error;
}

TEST(EstimateHomography, RecoversExactHomographyFromFourAndMany) {
  const Scene scene = MakeScene(SceneOptions());
  const Eigen::Matrix3d k = K(scene.camera);
  const Eigen::Matrix3d truth =
      k * TrueCalibratedHomography(scene) * k.inverse();
  Eigen::Matrix3d H;
  ASSERT_TRUE(
      EstimateHomography(scene.points1, scene.points2, {0, 1, 2, 3}, &H));
  EXPECT_LT(ProjectiveDistance(H, truth), 1e-9);
  EXPECT_NEAR(H.norm(), 1.0, 1e-12);
  ASSERT_TRUE(EstimateHomography(scene.points1, scene.points2,
                                 AllIndices(scene.points1.size()), &H));
  EXPECT_LT(ProjectiveDistance(H, truth), 1e-9);
  EXPECT_FALSE(EstimateHomography(scene.points1, scene.points2, {0, 1, 2}, &H));
  // Coincident points cannot be normalized.
  const std::vector<Eigen::Vector2d> same(8, Eigen::Vector2d(5, 5));
  EXPECT_FALSE(EstimateHomography(same, same, AllIndices(8), &H));
}

TEST(EstimateFundamental, RecoversExactRankTwoMatrix) {
  SceneOptions options;
  options.relief_m = 0.8;
  const Scene scene = MakeScene(options);
  const Eigen::Matrix3d truth = TrueFundamental(scene);
  Eigen::Matrix3d F;
  ASSERT_TRUE(EstimateFundamental(scene.points1, scene.points2,
                                  {0, 1, 2, 3, 4, 5, 6, 7}, &F));
  EXPECT_LT(ProjectiveDistance(F, truth), 1e-7);
  EXPECT_LT(std::abs(F.determinant()), 1e-12);
  ASSERT_TRUE(EstimateFundamental(scene.points1, scene.points2,
                                  AllIndices(scene.points1.size()), &F));
  EXPECT_LT(ProjectiveDistance(F, truth), 1e-9);
  double max_error = 0;
  for (size_t i = 0; i < scene.points1.size(); ++i) {
    max_error = std::max(
        max_error, SampsonErrorSquared(F, scene.points1[i], scene.points2[i]));
  }
  EXPECT_LT(std::sqrt(max_error), 1e-6);
  EXPECT_FALSE(EstimateFundamental(scene.points1, scene.points2,
                                   {0, 1, 2, 3, 4, 5, 6}, &F));
}

TEST(ScoreHomography, ExactMatchesScoreFullAndOffsetsAreOutliers) {
  Scene scene = MakeScene(SceneOptions());
  const Eigen::Matrix3d k = K(scene.camera);
  const Eigen::Matrix3d H = k * TrueCalibratedHomography(scene) * k.inverse();
  const size_t n = scene.points1.size();
  std::vector<char> inliers;
  ModelScore s =
      ScoreHomography(H, scene.points1, scene.points2, 1.0, &inliers);
  EXPECT_EQ(s.num_inliers, static_cast<int>(n));
  EXPECT_NEAR(s.score, 2 * n * kChi2TwoDof, 1e-6);
  // 1.5 px (chi2 2.25) passes, 3 px (chi2 9) fails with sigma 1.
  scene.points2[0].x() += 1.5;
  scene.points2[1].y() += 3.0;
  s = ScoreHomography(H, scene.points1, scene.points2, 1.0, &inliers);
  EXPECT_TRUE(inliers[0]);
  EXPECT_FALSE(inliers[1]);
  EXPECT_EQ(s.num_inliers, static_cast<int>(n) - 1);
  // With sigma 2, 3 px is chi2 2.25: inlier again.
  s = ScoreHomography(H, scene.points1, scene.points2, 2.0, &inliers);
  EXPECT_TRUE(inliers[1]);
  // A singular H scores nothing.
  s = ScoreHomography(Eigen::Matrix3d::Zero(), scene.points1, scene.points2,
                      1.0, &inliers);
  EXPECT_EQ(s.num_inliers, 0);
  EXPECT_EQ(s.score, 0);
}

TEST(ScoreHomography, GivesUpOnlyWhenTheBoundCannotBeReached) {
  SceneOptions options;
  options.outlier_fraction = 0.5;
  const Scene scene = MakeScene(options);
  const Eigen::Matrix3d k = K(scene.camera);
  const Eigen::Matrix3d H = k * TrueCalibratedHomography(scene) * k.inverse();
  const ModelScore full =
      ScoreHomography(H, scene.points1, scene.points2, 1.0, nullptr);
  EXPECT_TRUE(full.complete);
  EXPECT_EQ(full.num_inliers, 500);
  const ModelScore reachable = ScoreHomography(H, scene.points1, scene.points2,
                                               1.0, nullptr, full.score - 1e-6);
  EXPECT_TRUE(reachable.complete);
  EXPECT_EQ(reachable.score, full.score);
  const ModelScore hopeless = ScoreHomography(H, scene.points1, scene.points2,
                                              1.0, nullptr, full.score + 1.0);
  EXPECT_FALSE(hopeless.complete);
  EXPECT_LT(hopeless.num_inliers, 500);
  const ModelScore hopeless_f =
      ScoreFundamental(H, scene.points1, scene.points2, 1.0, nullptr, 1e9);
  EXPECT_FALSE(hopeless_f.complete);
}

TEST(ScoreFundamental, PerpendicularOffsetsAreOutliersAlongLineAreNot) {
  SceneOptions options;
  options.relief_m = 0.8;
  Scene scene = MakeScene(options);
  const Eigen::Matrix3d F = TrueFundamental(scene);
  const size_t n = scene.points1.size();
  std::vector<char> inliers;
  ModelScore s =
      ScoreFundamental(F, scene.points1, scene.points2, 1.0, &inliers);
  EXPECT_EQ(s.num_inliers, static_cast<int>(n));
  EXPECT_NEAR(s.score, 2 * n * kChi2TwoDof, 1e-6);
  // Move match 0 by 20 px along its epipolar line and match 1 by 3 px across.
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d l = F * scene.points1[i].homogeneous();
    const Eigen::Vector2d normal = l.head<2>().normalized();
    const Eigen::Vector2d along(-normal.y(), normal.x());
    scene.points2[i] +=
        i == 0 ? Eigen::Vector2d(20 * along) : Eigen::Vector2d(3 * normal);
  }
  s = ScoreFundamental(F, scene.points1, scene.points2, 1.0, &inliers);
  EXPECT_FALSE(inliers[1]);
  EXPECT_EQ(s.num_inliers, static_cast<int>(n) - 1);
  // Along its line x2 keeps the same pair of epipolar lines: still exact.
  EXPECT_TRUE(inliers[0]);
}

TEST(DecomposeHomography, TruthIsAmongTheEightMotions) {
  for (const uint64_t seed : {1, 2, 3}) {
    SceneOptions options;
    options.seed = seed;
    options.motion_m = Eigen::Vector3d(0.1 * seed, -0.2, 0.05 * seed);
    options.rotation_deg = Eigen::Vector3d(2.0 * seed, -1.0, 5.0);
    const Scene scene = MakeScene(options);
    Eigen::Vector3d n;
    double d;
    GroundPlane(scene, &n, &d);
    std::vector<Eigen::Vector3d> normals;
    // Any scale and sign of A.
    const std::vector<Rigid3d> motions =
        DecomposeHomography(-3.0 * TrueCalibratedHomography(scene), &normals);
    ASSERT_EQ(motions.size(), 8u);
    ASSERT_EQ(normals.size(), 8u);
    size_t best = 0;
    EXPECT_LT(BestMotionError(motions, scene.cam2_from_cam1, &best), 1e-6);
    EXPECT_LT((normals[best] - (n.z() < 0 ? -n : n)).norm(), 1e-9);
    for (const Rigid3d& m : motions) {
      EXPECT_NEAR(m.translation.norm(), 1.0, 1e-12);
    }
  }
  // A descent (translation along the normal) has fewer distinct motions.
  SceneOptions descent;
  descent.motion_m = Eigen::Vector3d(0, 0, -0.3);
  const Scene scene = MakeScene(descent);
  const std::vector<Rigid3d> motions =
      DecomposeHomography(TrueCalibratedHomography(scene), nullptr);
  EXPECT_EQ(motions.size(), 4u);
  size_t best = 0;
  // sqrt(d2^2 - d3^2) turns rounding into ~1e-8 rad here.
  EXPECT_LT(BestMotionError(motions, scene.cam2_from_cam1, &best), 1e-5);
  // Pure rotation: equal singular values, no motion.
  const Eigen::Matrix3d R =
      ExpSO3<double>(Eigen::Vector3d(0.01, 0.02, -0.03)).toRotationMatrix();
  EXPECT_TRUE(DecomposeHomography(R, nullptr).empty());
}

TEST(DecomposeEssential, TruthIsAmongTheFourMotions) {
  const Scene scene = MakeScene(SceneOptions());
  const std::vector<Rigid3d> motions =
      DecomposeEssential(-2.0 * EssentialFromPose(scene.cam2_from_cam1));
  ASSERT_EQ(motions.size(), 4u);
  size_t best = 0;
  EXPECT_LT(BestMotionError(motions, scene.cam2_from_cam1, &best), 1e-6);
  for (const Rigid3d& m : motions) {
    EXPECT_NEAR(m.rotation.toRotationMatrix().determinant(), 1.0, 1e-12);
  }
}

TEST(RefineRelativePose, ConvergesToTheTruthFromAPerturbedPose) {
  SceneOptions options;
  options.relief_m = 0.8;
  const Scene scene = MakeScene(options);
  const Eigen::Matrix3d k = K(scene.camera);
  const std::vector<int> all = AllIndices(scene.points1.size());
  const Rigid3d& truth = scene.cam2_from_cam1;
  const Rigid3d start(
      (truth.rotation * ExpSO3<double>(Eigen::Vector3d(0.01, -0.02, 0.01)))
          .normalized(),
      (truth.translation.normalized() + Eigen::Vector3d(0.05, 0.05, -0.03))
          .normalized());
  const Rigid3d refined =
      RefineRelativePose(k, k, scene.points1, scene.points2, all, start, 20);
  size_t best = 0;
  EXPECT_LT(BestMotionError({refined}, truth, &best), 1e-6);
  EXPECT_NEAR(refined.translation.norm(), 1.0, 1e-12);
  // Too few matches: the (normalized) start comes back.
  const Rigid3d same =
      RefineRelativePose(k, k, scene.points1, scene.points2, {0, 1, 2}, start);
  EXPECT_LT(BestMotionError({same}, start, &best), 1e-12);
}

TEST(EssentialFromPose, IsCrossTimesRotationWithUnitTranslation) {
  const Rigid3d pose(ExpSO3<double>(Eigen::Vector3d(0.1, -0.2, 0.3)),
                     Eigen::Vector3d(2, -4, 4));
  const Eigen::Matrix3d E = EssentialFromPose(pose);
  EXPECT_LT((E - Hat<double>(Eigen::Vector3d(1, -2, 2) / 3.0) *
                     pose.rotation.toRotationMatrix())
                .norm(),
            1e-12);
  EXPECT_TRUE(EssentialFromPose(Rigid3d()).isZero());
}

TEST(SampsonError, MatchesHalfTheSquaredOffsetOfARectifiedPair) {
  // Pure x translation: x2^T F x1 = v1 - v2; the optimal correction moves
  // both points by half of the vertical offset.
  Eigen::Matrix3d F;
  F << 0, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_NEAR(SampsonErrorSquared(F, {10, 20}, {50, 23}), 4.5, 1e-12);
  EXPECT_NEAR(SampsonErrorSquared(7.0 * F, {10, 20}, {50, 23}), 4.5, 1e-12);
  EXPECT_EQ(SampsonErrorSquared(F, {10, 20}, {-30, 20}), 0);
}

}  // namespace
}  // namespace dcslam
