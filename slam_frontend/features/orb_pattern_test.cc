#include "slam_frontend/features/orb_pattern.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

namespace dcslam {
namespace {

TEST(OrbPattern, DeterministicAndSeedDependent) {
  const OrbPattern a = GenerateOrbPattern(7), b = GenerateOrbPattern(7);
  const OrbPattern c = GenerateOrbPattern(8);
  int same_ab = 0, same_ac = 0;
  for (int i = 0; i < 256; ++i) {
    same_ab += std::tie(a[i].x1, a[i].y1, a[i].x2, a[i].y2) ==
               std::tie(b[i].x1, b[i].y1, b[i].x2, b[i].y2);
    same_ac += std::tie(a[i].x1, a[i].y1, a[i].x2, a[i].y2) ==
               std::tie(c[i].x1, c[i].y1, c[i].x2, c[i].y2);
  }
  EXPECT_EQ(same_ab, 256);
  EXPECT_LT(same_ac, 10);
  // The default table is the same object every time.
  EXPECT_EQ(&DefaultOrbPattern(), &DefaultOrbPattern());
}

TEST(OrbPattern, PairsAreInsideTheDiscDistinctAndGaussian) {
  const OrbPattern& pattern = DefaultOrbPattern();
  std::set<std::tuple<int, int, int, int>> pairs;
  double sum2 = 0.0;
  for (const OrbPointPair& p : pattern) {
    EXPECT_LE(p.x1 * p.x1 + p.y1 * p.y1, kOrbPatternRadius * kOrbPatternRadius);
    EXPECT_LE(p.x2 * p.x2 + p.y2 * p.y2, kOrbPatternRadius * kOrbPatternRadius);
    const int dx = p.x1 - p.x2, dy = p.y1 - p.y2;
    EXPECT_GE(dx * dx + dy * dy, 4);
    const auto a = std::make_pair(p.x1, p.y1), b = std::make_pair(p.x2, p.y2);
    const auto key =
        std::make_tuple(std::min(a, b).first, std::min(a, b).second,
                        std::max(a, b).first, std::max(a, b).second);
    EXPECT_TRUE(pairs.insert(key).second);
    sum2 += p.x1 * p.x1 + p.y1 * p.y1 + p.x2 * p.x2 + p.y2 * p.y2;
  }
  // Per-coordinate sigma 31 / 5 = 6.2 px, a bit less after clipping.
  const double sigma = std::sqrt(sum2 / (4 * 256));
  EXPECT_GT(sigma, 5.0);
  EXPECT_LT(sigma, 6.5);
}

}  // namespace
}  // namespace dcslam
