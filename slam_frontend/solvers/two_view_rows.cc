#include "slam_frontend/solvers/two_view_rows.h"

#include "colmap_ext/util/check.h"

namespace dcslam {

TwoViewGeometry DegenerateGeometryRow() {
  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometry::kDegenerate;
  geometry.matches.resize(0, 2);
  return geometry;
}

TwoViewGeometry CalibratedGeometryRow(
    const RelativeGeometry& relative,
    const std::vector<std::pair<point2D_t, point2D_t>>& matches,
    int min_inliers) {
  DCSLAM_CHECK(relative.inliers.size() == matches.size(),
               "relative geometry has " << relative.inliers.size()
                                        << " inlier flags for "
                                        << matches.size() << " matches");
  if (relative.num_inliers < min_inliers) return DegenerateGeometryRow();
  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometry::kCalibrated;
  geometry.matches.resize(relative.num_inliers, 2);
  int row = 0;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (!relative.inliers[i]) continue;
    geometry.matches(row, 0) = matches[i].first;
    geometry.matches(row++, 1) = matches[i].second;
  }
  geometry.E = relative.E;
  geometry.F = relative.F;
  const Eigen::Quaterniond& q = relative.cam2_from_cam1.rotation;
  geometry.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  geometry.tvec = relative.cam2_from_cam1.translation.normalized();
  return geometry;
}

}  // namespace dcslam
