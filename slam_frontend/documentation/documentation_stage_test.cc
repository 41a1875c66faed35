#include "slam_frontend/documentation/documentation_stage.h"

#include <gtest/gtest.h>

#include <string>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

TEST(ParseTimeOffsetSeconds, NumbersOfSecondsBelowAnHour) {
  EXPECT_FALSE(ParseTimeOffsetSeconds("").has_value());  // unset
  EXPECT_EQ(ParseTimeOffsetSeconds("0.3"), std::optional<double>(0.3));
  EXPECT_EQ(ParseTimeOffsetSeconds("-1.25"), std::optional<double>(-1.25));
  EXPECT_EQ(ParseTimeOffsetSeconds("2e-3"), std::optional<double>(0.002));
  EXPECT_EQ(ParseTimeOffsetSeconds(" 0.5 "), std::optional<double>(0.5));
  for (const std::string bad :
       {"0.3s", "abc", "nan", "inf", "3600", "-7200", "0.3 0.4"}) {
    try {
      ParseTimeOffsetSeconds(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("'" + bad + "'"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace dcslam
