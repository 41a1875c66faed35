// ORB-SLAM2's ComputeStereoMatches on a rectified pair: descriptor search
// along the row band, SAD refinement with a sub-pixel parabola at the left
// keypoint's octave, then median-based outlier rejection.
#pragma once

#include <vector>

#include "slam_frontend/features/orb_extractor.h"

namespace dcslam {

struct StereoMatcherOptions {
  // Of 256 bits; matches need a strictly smaller Hamming distance
  // (ORB-SLAM2: (TH_HIGH + TH_LOW) / 2).
  int max_descriptor_distance = 75;
  int sad_window_half_size = 5;   // 11 x 11 SAD at the keypoint's octave.
  int sad_search_half_range = 5;  // +-5 level px.
  // Drop matches with SAD > factor * median SAD (ORB-SLAM2: 1.5 * 1.4).
  // Here the SAD is zero-mean and relative to the left patch's contrast, so
  // contrasty (well localized) patches are not the ones dropped.
  double outlier_median_factor = 2.1;
  // Depth bounds narrow the disparity window [0, fx) px (depth >= baseline);
  // 0 = no bound.
  double min_depth_m = 0.0;
  double max_depth_m = 0.0;

  void Check() const;
};

struct StereoMatches {
  // Level-0 COLMAP px in the right image, or -1 when unmatched.
  std::vector<float> u_right;
  std::vector<float> depth;      // Metres (fx * baseline / disparity), or -1.
  std::vector<int> right_index;  // Matched right keypoint, or -1.
  int num_matches = 0;
};

// `left` and `right` come from extractors with the same pyramid scales; the
// rows of a rectified pair agree, u_left - u_right is the disparity. Throws
// dcslam::Error on inconsistent input. Deterministic.
StereoMatches MatchStereo(const OrbFeatures& left, const OrbFeatures& right,
                          double focal_length_px, double baseline_m,
                          const StereoMatcherOptions& options);

}  // namespace dcslam
