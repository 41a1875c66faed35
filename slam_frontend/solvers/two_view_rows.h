// The COLMAP two_view_geometries row of a relative geometry that the SLAM
// derived from two poses (documentation fragments, linked fragments).
#pragma once

#include <utility>
#include <vector>

#include "colmap_ext/scene/database.h"
#include "slam_frontend/solvers/two_view.h"

namespace dcslam {

// CALIBRATED with E, F, qvec (cam2_from_cam1) and the unit translation and
// the inlier matches, when `relative` has at least min_inliers of
// `matches` (relative.inliers is parallel to it); otherwise DEGENERATE
// without matches, as COLMAP's verification stores such a pair.
TwoViewGeometry CalibratedGeometryRow(
    const RelativeGeometry& relative,
    const std::vector<std::pair<point2D_t, point2D_t>>& matches,
    int min_inliers);

// The DEGENERATE row without matches.
TwoViewGeometry DegenerateGeometryRow();

}  // namespace dcslam
