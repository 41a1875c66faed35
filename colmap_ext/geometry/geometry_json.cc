#include "colmap_ext/geometry/geometry_json.h"

#include <vector>

namespace dcslam {

Json Vector3Json(const Eigen::Vector3d& v) {
  return Json::ArrayOf(std::vector<double>{v.x(), v.y(), v.z()});
}

Json QuaternionWxyzJson(const Eigen::Quaterniond& q) {
  return Json::ArrayOf(std::vector<double>{q.w(), q.x(), q.y(), q.z()});
}

}  // namespace dcslam
