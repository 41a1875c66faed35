#include "colmap_ext/geometry/alignment.h"

#include <gtest/gtest.h>

#include <random>

namespace dcslam {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(*rng), u(*rng), u(*rng));
  return pts;
}

const Sim3d kTruth(1.7, ExpSO3<double>(Eigen::Vector3d(0.3, -0.5, 1.1)),
                   Eigen::Vector3d(2.0, -1.0, 0.5));

TEST(Alignment, ExactSim3Rigid3AndRotation) {
  std::mt19937 rng(4);
  const auto src = RandomPoints(10, &rng);
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) dst.push_back(kTruth * p);
  Sim3d est;
  ASSERT_TRUE(EstimateAlignment(AlignmentModel::kSim3, src, dst, {}, &est));
  EXPECT_NEAR(est.scale, 1.7, 1e-12);
  EXPECT_LT(RotationAngleDeg(est.rotation.conjugate() * kTruth.rotation), 1e-9);
  EXPECT_LT((est.translation - kTruth.translation).norm(), 1e-10);

  const Sim3d rigid_truth(1.0, kTruth.rotation, kTruth.translation);
  dst.clear();
  for (const auto& p : src) dst.push_back(rigid_truth * p);
  ASSERT_TRUE(EstimateAlignment(AlignmentModel::kRigid3, src, dst, {}, &est));
  EXPECT_EQ(est.scale, 1.0);
  EXPECT_LT((est.translation - kTruth.translation).norm(), 1e-10);

  dst.clear();
  for (const auto& p : src) dst.push_back(kTruth.rotation * p);
  ASSERT_TRUE(EstimateAlignment(AlignmentModel::kRotation, src, dst, {}, &est));
  EXPECT_LT(RotationAngleDeg(est.rotation.conjugate() * kTruth.rotation), 1e-9);
  EXPECT_EQ(est.translation.norm(), 0.0);
}

TEST(Alignment, WeightsSelectPoints) {
  std::mt19937 rng(5);
  auto src = RandomPoints(8, &rng);
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) dst.push_back(kTruth * p);
  dst[0] += Eigen::Vector3d(10, 10, 10);  // Outlier given zero weight.
  std::vector<double> w(8, 1.0);
  w[0] = 0.0;
  Sim3d est;
  ASSERT_TRUE(EstimateAlignment(AlignmentModel::kSim3, src, dst, w, &est));
  EXPECT_NEAR(est.scale, 1.7, 1e-12);
}

TEST(Alignment, DegenerateInputFails) {
  std::vector<Eigen::Vector3d> line = {
      {0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  Sim3d est;
  EXPECT_FALSE(EstimateAlignment(AlignmentModel::kSim3, line, line, {}, &est));
  std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(EstimateAlignment(AlignmentModel::kSim3, two, two, {}, &est));
  std::vector<Eigen::Vector3d> same(5, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(EstimateAlignment(AlignmentModel::kSim3, same, same, {}, &est));
}

TEST(Alignment, NoisyFitIsUnbiased) {
  std::mt19937 rng(6);
  std::normal_distribution<double> noise(0.0, 0.01);
  const auto src = RandomPoints(500, &rng);
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) {
    dst.push_back(kTruth * p +
                  Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  Sim3d est;
  ASSERT_TRUE(EstimateAlignment(AlignmentModel::kSim3, src, dst, {}, &est));
  EXPECT_NEAR(est.scale, 1.7, 1e-3);
  EXPECT_LT(RotationAngleDeg(est.rotation.conjugate() * kTruth.rotation), 0.05);
}

TEST(Alignment, RansacRejectsOutliers) {
  std::mt19937 rng(7);
  const auto src = RandomPoints(100, &rng);
  std::vector<Eigen::Vector3d> dst;
  std::uniform_real_distribution<double> u(-20, 20);
  for (size_t i = 0; i < src.size(); ++i) {
    dst.push_back(i % 3 == 0 ? Eigen::Vector3d(u(rng), u(rng), u(rng))
                             : kTruth * src[i]);
  }
  RansacAlignmentOptions options;
  options.max_error = 0.01;
  const auto result =
      EstimateAlignmentRansac(AlignmentModel::kSim3, src, dst, options);
  ASSERT_TRUE(result.success);
  EXPECT_EQ(result.num_inliers, 66u);
  for (size_t i = 0; i < src.size(); ++i) {
    EXPECT_EQ(result.inlier_mask[i] != 0, i % 3 != 0) << i;
  }
  EXPECT_NEAR(result.dst_from_src.scale, 1.7, 1e-9);
  EXPECT_LT(result.rmse, 1e-9);
  // Deterministic for a seed.
  const auto again =
      EstimateAlignmentRansac(AlignmentModel::kSim3, src, dst, options);
  EXPECT_EQ(again.num_trials, result.num_trials);
}

TEST(Alignment, RansacFailsOnPureNoise) {
  std::mt19937 rng(8);
  const auto src = RandomPoints(30, &rng);
  const auto dst = RandomPoints(30, &rng);
  RansacAlignmentOptions options;
  options.max_error = 1e-3;
  options.min_inlier_ratio = 0.5;
  EXPECT_FALSE(EstimateAlignmentRansac(AlignmentModel::kSim3, src, dst, options)
                   .success);
}

}  // namespace
}  // namespace dcslam
