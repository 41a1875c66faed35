// Feature matches for the two-view initialization of a documentation
// fragment, before any landmark exists.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/map/frame.h"

namespace dcslam {

struct InitMatchOptions {
  int max_distance = 50;  // Hamming, of 256 bits (ORB-SLAM2's TH_LOW).
  float nn_ratio = 0.8f;  // Best / second best among the candidates.
  bool check_orientation = true;
  int histogram_bins = 30;
  void Check() const;
};

using FeatureMatches = std::vector<std::pair<uint32_t, uint32_t>>;

// The paper's (ORB-SLAM2 SearchForInitialization): each feature of f1 is
// matched among the features of f2 at the same pyramid level within
// `radius_px` (undistorted, full-resolution px) of its position. One to
// one; pairs sorted by the f1 index.
FeatureMatches MatchInWindow(const FrameFeatures& f1, const FrameFeatures& f2,
                             double radius_px, const InitMatchOptions& options);

// Trajectory-guided: with the predicted metric motion cam2_from_cam1, a
// feature of f1 can only appear in f2 on the segment of its epipolar line
// spanned by scene depths [min_depth_m, max_depth_m] (in view 1). Searches
// within band_px (at level 0, times the level's scale) of that segment, at
// the feature's level +-1. Far fewer look-alikes compete than in a window,
// which matters on repetitive ground.
FeatureMatches MatchAlongEpipolarSegments(
    const SlamCamera& camera, const FrameFeatures& f1, const FrameFeatures& f2,
    const Rigid3d& cam2_from_cam1, double min_depth_m, double max_depth_m,
    double band_px, const InitMatchOptions& options);

}  // namespace dcslam
