// The database side of the fragment linker: matches and two-view geometries
// for the image pairs of different groups that share landmarks after
// linking, in the form documentation_output writes for pairs within a
// fragment (so COLMAP's mapper and triangulator see the links).
//
// The database keypoints are distorted COLMAP pixels. E, F and the Sampson
// test are computed on the keypoints undistorted through the camera model
// (Camera::CamFromImg) and mapped back with the same camera's fx, fy, cx,
// cy: F is then exact for those undistorted pixels (as COLMAP's own
// calibrated verification, which works on undistorted normalized points),
// and the Sampson error stays in pixels of nearly the original scale.
#pragma once

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"

namespace dcslam {

struct LinkPairOptions {
  // A cross-group pair gets rows when it shares this many landmarks
  // (documentation_output's min_pair_landmarks).
  int min_pair_matches = 15;
  // Sampson bound (undistorted px) and inliers needed for CALIBRATED;
  // fewer inliers give DEGENERATE without matches, as COLMAP stores it.
  double max_epipolar_error_px = 4.0;
  int min_pair_inliers = 15;
  // Before a bundle adjustment the two images' poses are in different
  // fragments' frames (cm and tenths of a degree apart): up to tens of px
  // of epipolar error, so a third of the pairs would be DEGENERATE. When
  // the poses leave matches outside the bound, the relative pose is
  // refined on the matches (Sampson LM from the poses' relative pose, on
  // the matches within max(refine_gate_px, 3 x the median error), then
  // within 2x and 1x the bound). The result is kept if it has more inliers
  // and turns by at most max_refine_rotation_deg (a small overlap patch on
  // flat ground can make E ill-conditioned). Consistent poses (after a
  // bundle adjustment) keep the poses' geometry.
  bool refine_relative_pose = true;
  double refine_gate_px = 20.0;
  double max_refine_rotation_deg = 3.0;
  // Pairs that already have matches or a geometry are skipped, unless this
  // is set (then both rows are replaced).
  bool overwrite_existing = false;
  void Check() const;
};

struct LinkPairCounts {
  int64_t num_pairs = 0;  // Cross-group pairs sharing >= min_pair_matches.
  int64_t num_written = 0;
  int64_t num_calibrated = 0;
  int64_t num_degenerate = 0;
  int64_t num_skipped_existing = 0;
  int64_t num_replaced = 0;
  double time_s = 0;
  Json ToJson() const;
};

using LinkFeaturePairs = std::vector<std::pair<point2D_t, point2D_t>>;

// The two_view_geometries row of images 1 -> 2 from their poses (or the
// refinement above): CALIBRATED with E, F, cam2_from_cam1 (unit
// translation) and the matches within the Sampson bound, or DEGENERATE
// without matches (also when the centres coincide).
TwoViewGeometry LinkPairGeometry(const Camera& camera1, const Image& image1,
                                 const Camera& camera2, const Image& image2,
                                 const LinkFeaturePairs& matches,
                                 const LinkPairOptions& options);

// Writes matches (every feature pair observing a common landmark) and the
// geometry of each image pair of different groups sharing >=
// min_pair_matches landmarks, in one transaction. Every model image must
// be in group_of_image, and every image of such a pair must be a
// documentation image of the database (dcslam_image_times on the sensor
// with role "documentation") with the model's name and keypoint count;
// otherwise dcslam::Error before anything is written.
LinkPairCounts WriteLinkPairs(const Reconstruction& model,
                              const std::map<image_t, int64_t>& group_of_image,
                              const LinkPairOptions& options,
                              Database* database);

}  // namespace dcslam
