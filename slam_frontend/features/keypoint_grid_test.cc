#include "slam_frontend/features/keypoint_grid.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

TEST(KeypointGrid, MatchesBruteForce) {
  std::mt19937_64 rng(3);
  // Some points beyond the image, as undistorted keypoints can be.
  std::uniform_real_distribution<float> ux(-30, 670), uy(-30, 390);
  std::uniform_int_distribution<int> octave(0, 7), level(-1, 7);
  std::uniform_real_distribution<float> radius(0, 60);
  std::vector<Eigen::Vector2f> points(3000);
  std::vector<int> octaves(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    points[i] = Eigen::Vector2f(ux(rng), uy(rng));
    octaves[i] = octave(rng);
  }
  const KeypointGrid grid(points, octaves, 640, 360);
  EXPECT_EQ(grid.size(), points.size());
  size_t total = 0;
  for (int q = 0; q < 2000; ++q) {
    const float x = ux(rng), y = uy(rng), r = radius(rng);
    int lo = level(rng), hi = level(rng);
    if (q % 3 == 0) lo = hi = -1;
    std::vector<uint32_t> expected;
    for (size_t i = 0; i < points.size(); ++i) {
      if (lo >= 0 && octaves[i] < lo) continue;
      if (hi >= 0 && octaves[i] > hi) continue;
      if (std::abs(points[i].x() - x) <= r &&
          std::abs(points[i].y() - y) <= r) {
        expected.push_back(static_cast<uint32_t>(i));
      }
    }
    ASSERT_EQ(grid.FeaturesInArea(x, y, r, lo, hi), expected)
        << "query " << q << " at " << x << ", " << y << " r " << r;
    total += expected.size();
  }
  EXPECT_GT(total, 10000u);  // The queries did find things.
}

TEST(KeypointGrid, WindowIsInclusiveAndEmptyInputsWork) {
  const KeypointGrid grid({Eigen::Vector2f(10, 10), Eigen::Vector2f(20, 10)},
                          {0, 3}, 100, 100);
  EXPECT_EQ(grid.FeaturesInArea(15, 10, 5), (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(grid.FeaturesInArea(15, 10, 4.9f).size(), 0u);
  EXPECT_EQ(grid.FeaturesInArea(15, 10, 5, 1), (std::vector<uint32_t>{1}));
  EXPECT_EQ(grid.FeaturesInArea(15, 10, 5, -1, 2), (std::vector<uint32_t>{0}));
  EXPECT_EQ(grid.FeaturesInArea(15, 10, -1).size(), 0u);
  const KeypointGrid empty({}, {}, 10, 10);
  EXPECT_EQ(empty.FeaturesInArea(5, 5, 100).size(), 0u);
}

TEST(KeypointGrid, RejectsBadInput) {
  EXPECT_THROW(KeypointGrid({Eigen::Vector2f(1, 1)}, {}, 10, 10), Error);
  EXPECT_THROW(KeypointGrid({}, {}, 0, 10), Error);
  EXPECT_THROW(KeypointGrid({Eigen::Vector2f(NAN, 1)}, {0}, 10, 10), Error);
}

}  // namespace
}  // namespace dcslam
