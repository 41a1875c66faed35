#include "slam_frontend/matching/match_util.h"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "colmap_ext/util/check.h"
#include "slam_frontend/matching/matcher.h"

namespace dcslam {
namespace {

TEST(RotationHistogram, BinsRoundToNearestAndWrap) {
  const RotationHistogram histogram(30);  // 12 deg bins.
  EXPECT_EQ(histogram.Bin(0.f), 0);
  EXPECT_EQ(histogram.Bin(5.9f), 0);
  EXPECT_EQ(histogram.Bin(6.1f), 1);
  EXPECT_EQ(histogram.Bin(12.f), 1);
  EXPECT_EQ(histogram.Bin(90.f), 8);  // 7.5 rounds up.
  EXPECT_EQ(histogram.Bin(353.f), 29);
  EXPECT_EQ(histogram.Bin(355.f), 0);  // 29.58 -> 30 -> 0.
  EXPECT_EQ(histogram.Bin(-5.f), 0);
  EXPECT_EQ(histogram.Bin(-12.f), 29);
  EXPECT_EQ(histogram.Bin(720.f + 24.f), 2);
  EXPECT_EQ(histogram.Bin(std::numeric_limits<float>::quiet_NaN()), -1);
}

TEST(RotationHistogram, KeepsThreeDominantBins) {
  RotationHistogram histogram(30);
  uint32_t id = 0;
  std::vector<uint32_t> expected_rejected;
  const auto add = [&](float angle, int count, bool kept) {
    for (int i = 0; i < count; ++i) {
      if (!kept) expected_rejected.push_back(id);
      histogram.Add(angle, id++);
    }
  };
  add(0.f, 100, true);   // First.
  add(48.f, 20, true);   // Second (>= 10%).
  add(96.f, 10, true);   // Third, exactly 10%.
  add(144.f, 9, false);  // Fourth.
  add(200.f, 3, false);
  histogram.Add(std::numeric_limits<float>::infinity(), id);
  expected_rejected.push_back(id++);
  EXPECT_EQ(histogram.Rejected(), expected_rejected);
}

TEST(RotationHistogram, DropsSmallSecondAndThirdBins) {
  RotationHistogram histogram(30);
  for (uint32_t i = 0; i < 100; ++i) histogram.Add(180.f, i);
  histogram.Add(0.f, 100);  // 1% and
  histogram.Add(30.f, 101);
  histogram.Add(30.f, 102);  // 2%: both dropped.
  EXPECT_EQ(histogram.Rejected(), (std::vector<uint32_t>{100, 101, 102}));

  RotationHistogram tie(30);  // Ties keep the lower bins.
  for (uint32_t i = 0; i < 4; ++i) tie.Add(12.f * i, i);
  EXPECT_EQ(tie.Rejected(), (std::vector<uint32_t>{3}));
  EXPECT_TRUE(RotationHistogram(30).Rejected().empty());
  EXPECT_THROW(RotationHistogram(0), Error);
}

TEST(BestTwo, TracksBestSecondAndLevels) {
  BestTwo best;
  EXPECT_FALSE(best.Found());
  EXPECT_TRUE(best.PassesRatio(0.6f));
  best.Add(40, 3, 1);
  EXPECT_TRUE(best.PassesRatio(0.6f));  // No second yet.
  best.Add(20, 7, 2);
  best.Add(20, 9, 2);  // Tie: the earlier index stays best.
  best.Add(30, 11, 4);
  EXPECT_EQ(best.index1, 7);
  EXPECT_EQ(best.dist1, 20);
  EXPECT_EQ(best.level1, 2);
  EXPECT_EQ(best.dist2, 20);
  EXPECT_EQ(best.level2, 2);
  EXPECT_FALSE(best.PassesRatio(0.9f));
  BestTwo clear;
  clear.Add(10, 0);
  clear.Add(40, 1);
  EXPECT_TRUE(clear.PassesRatio(0.3f));    // 10 < 12.
  EXPECT_FALSE(clear.PassesRatio(0.25f));  // 10 == 10.
}

TEST(ForEachCommonNode, VisitsSharedNodesInOrder) {
  using Entries = std::vector<std::pair<uint32_t, std::vector<uint32_t>>>;
  const Entries a = {{1, {0}}, {3, {1, 2}}, {4, {3}}, {9, {4}}, {12, {5}}};
  const Entries b = {{0, {7}}, {3, {8}}, {5, {9}}, {9, {10, 11}}, {13, {12}}};
  std::vector<std::pair<uint32_t, uint32_t>> visited;
  ForEachCommonNode(a, b, [&](const auto& ia, const auto& ib) {
    visited.emplace_back(ia.front(), ib.front());
  });
  EXPECT_EQ(visited,
            (std::vector<std::pair<uint32_t, uint32_t>>{{1, 8}, {4, 10}}));
  int calls = 0;
  ForEachCommonNode(a, Entries{}, [&](const auto&, const auto&) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(MatcherOptions, CheckRejectsBadValues) {
  MatcherOptions options;
  EXPECT_NO_THROW(options.Check());
  options.th_high = 300;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_THROW(Matcher{options}, Error);
  options = MatcherOptions();
  options.th_low = -1;
  EXPECT_THROW(options.Check(), Error);
  options = MatcherOptions();
  options.histogram_bins = 0;
  EXPECT_THROW(options.Check(), Error);
  options = MatcherOptions();
  options.triangulation_nn_ratio = 1.5f;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace dcslam
