#include "slam_frontend/features/keypoint_distribution.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

std::vector<DistributionCandidate> RandomCandidates(int n, float x0, float y0,
                                                    float x1, float y1,
                                                    std::mt19937_64* rng) {
  std::uniform_real_distribution<float> ux(x0, x1), uy(y0, y1), ur(0, 100);
  std::vector<DistributionCandidate> out(n);
  for (auto& c : out) {
    c.pt = Eigen::Vector2f(std::floor(ux(*rng)), std::floor(uy(*rng)));
    c.response = ur(*rng);
  }
  return out;
}

TEST(DistributeQuadtree, KeepsAllWhenUnderBudgetAndNoneForZeroBudget) {
  std::mt19937_64 rng(1);
  const auto c = RandomCandidates(50, 0, 0, 100, 100, &rng);
  const Eigen::Vector2f lo(0, 0), hi(100, 100);
  EXPECT_EQ(DistributeQuadtree(c, lo, hi, 50).size(), 50u);
  EXPECT_EQ(DistributeQuadtree(c, lo, hi, 0).size(), 0u);
  EXPECT_EQ(DistributeQuadtree({}, lo, hi, 10).size(), 0u);
  EXPECT_THROW(DistributeQuadtree(c, lo, lo, 10), Error);
}

TEST(DistributeQuadtree, MeetsTheBudgetAndSpreadsAClusteredSet) {
  std::mt19937_64 rng(2);
  // 90% of the candidates in the top-left 10% x 10% corner.
  auto c = RandomCandidates(9000, 0, 0, 64, 36, &rng);
  const auto rest = RandomCandidates(1000, 0, 0, 640, 360, &rng);
  c.insert(c.end(), rest.begin(), rest.end());
  const std::vector<int> picked = DistributeQuadtree(
      c, Eigen::Vector2f(0, 0), Eigen::Vector2f(640, 360), 300);
  ASSERT_EQ(picked.size(), 300u);
  EXPECT_TRUE(std::is_sorted(picked.begin(), picked.end()));
  EXPECT_EQ(std::adjacent_find(picked.begin(), picked.end()), picked.end());
  int in_corner = 0;
  for (const int i : picked) in_corner += c[i].pt.x() < 64 && c[i].pt.y() < 36;
  // Uniform coverage would put ~1% there; by count it would be 90%.
  EXPECT_LT(in_corner, 300 * 0.15);
  // Deterministic.
  EXPECT_EQ(picked, DistributeQuadtree(c, Eigen::Vector2f(0, 0),
                                       Eigen::Vector2f(640, 360), 300));
}

TEST(DistributeQuadtree, KeepsTheStrongestOfNeighbours) {
  // Four well separated pairs of neighbours; budget 4: one per pair, the
  // stronger one.
  std::vector<DistributionCandidate> c;
  const float corners[4][2] = {{10, 10}, {90, 10}, {10, 90}, {90, 90}};
  for (int k = 0; k < 4; ++k) {
    DistributionCandidate a, b;
    a.pt = Eigen::Vector2f(corners[k][0], corners[k][1]);
    b.pt = a.pt + Eigen::Vector2f(1, 1);
    a.response = 10.f + k;
    b.response = (k % 2 == 0) ? 50.f : 1.f;
    c.push_back(a);
    c.push_back(b);
  }
  const std::vector<int> picked = DistributeQuadtree(
      c, Eigen::Vector2f(0, 0), Eigen::Vector2f(100, 100), 4);
  EXPECT_EQ(picked, (std::vector<int>{1, 2, 5, 6}));
}

TEST(DistributeQuadtree, CoincidentPointsTerminate) {
  std::vector<DistributionCandidate> c(20);
  for (int i = 0; i < 20; ++i) {
    c[i].pt = Eigen::Vector2f(5, 5);
    c[i].response = static_cast<float>(i % 7);
  }
  const std::vector<int> picked =
      DistributeQuadtree(c, Eigen::Vector2f(0, 0), Eigen::Vector2f(10, 10), 5);
  ASSERT_EQ(picked.size(), 1u);
  EXPECT_EQ(picked[0], 6);  // First with the maximum response.
}

}  // namespace
}  // namespace dcslam
