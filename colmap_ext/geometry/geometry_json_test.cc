#include "colmap_ext/geometry/geometry_json.h"

#include <gtest/gtest.h>

namespace dcslam {
namespace {

TEST(GeometryJson, ComponentOrderAndExactValues) {
  EXPECT_EQ(Vector3Json(Eigen::Vector3d(0.1, -2, 3e-9)).Dump(0),
            "[0.1,-2,3e-09]");
  const Eigen::Quaterniond q(0.5, -0.5, 0.5, 0.5);  // w, x, y, z
  EXPECT_EQ(QuaternionWxyzJson(q).Dump(0), "[0.5,-0.5,0.5,0.5]");
  // Round trip through text keeps every bit.
  const Eigen::Vector3d v(1.0 / 3, 2e300, -7.25);
  const Json back = Json::Parse(Vector3Json(v).Dump(0));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(back[i].AsDouble(), v[i]);
}

}  // namespace
}  // namespace dcslam
