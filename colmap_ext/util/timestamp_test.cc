#include "colmap_ext/util/timestamp.h"

#include <gtest/gtest.h>

namespace dcslam {
namespace {

TEST(Timestamp, FormatIsExactNineDecimals) {
  EXPECT_EQ(FormatSecondsExact(1700000000123456789), "1700000000.123456789");
  EXPECT_EQ(FormatSecondsExact(0), "0.000000000");
  EXPECT_EQ(FormatSecondsExact(-250000000), "-0.250000000");
  EXPECT_EQ(FormatSecondsExact(5), "0.000000005");
}

TEST(Timestamp, ParseIsExact) {
  int64_t ns = 0;
  ASSERT_TRUE(ParseSecondsExact("1700000000.123456789", &ns));
  EXPECT_EQ(ns, 1700000000123456789);
  ASSERT_TRUE(ParseSecondsExact("12", &ns));
  EXPECT_EQ(ns, 12000000000);
  ASSERT_TRUE(ParseSecondsExact("-0.3", &ns));
  EXPECT_EQ(ns, -300000000);
  ASSERT_TRUE(ParseSecondsExact("1.0000000005", &ns));
  EXPECT_EQ(ns, 1000000001);  // Rounded at the 10th decimal.
  EXPECT_FALSE(ParseSecondsExact("", &ns));
  EXPECT_FALSE(ParseSecondsExact("1.2.3", &ns));
  EXPECT_FALSE(ParseSecondsExact("1e9", &ns));
  EXPECT_FALSE(ParseSecondsExact(".", &ns));
}

TEST(Timestamp, RoundTripOverManyValues) {
  for (int64_t ns = -3000000007; ns < 3000000000; ns += 123456789) {
    int64_t back = 0;
    ASSERT_TRUE(ParseSecondsExact(FormatSecondsExact(ns), &back));
    EXPECT_EQ(back, ns);
  }
}

}  // namespace
}  // namespace dcslam
