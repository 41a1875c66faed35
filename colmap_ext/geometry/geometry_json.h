// JSON arrays of Eigen vectors and quaternions for run reports, so every
// report writes them in the same order ([x, y, z]; [w, x, y, z]).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "colmap_ext/util/json.h"

namespace dcslam {

// [x, y, z].
Json Vector3Json(const Eigen::Vector3d& v);
// [w, x, y, z], Hamilton, as COLMAP writes QW QX QY QZ.
Json QuaternionWxyzJson(const Eigen::Quaterniond& q);

}  // namespace dcslam
