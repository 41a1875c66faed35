#include "colmap_ext/util/math.h"

#include <gtest/gtest.h>

namespace dcslam {
namespace {

TEST(Math, MedianAndQuantile) {
  EXPECT_EQ(Median({}), 0.0);
  EXPECT_EQ(Median({3.0}), 3.0);
  EXPECT_EQ(Median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 3.0);  // Upper median.
  const std::vector<double> v = {9, 0, 8, 1, 7, 2, 6, 3, 5, 4};
  EXPECT_EQ(Quantile(v, 0.0), 0.0);
  EXPECT_EQ(Quantile(v, 0.25), 2.0);
  EXPECT_EQ(Quantile(v, 0.999), 9.0);
  EXPECT_EQ(Quantile(v, 1.0), 9.0);
}

}  // namespace
}  // namespace dcslam
