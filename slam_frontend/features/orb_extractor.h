// ORB features (FAST corners spread by quadtree over an image pyramid,
// intensity-centroid orientation, steered BRIEF), ORB-SLAM style.
//
// Pixel convention: a keypoint found at pixel index (x_L, y_L) of pyramid
// level L is reported at level-0 COLMAP coordinates ((x_L + 0.5) * s_L,
// (y_L + 0.5) * s_L), s_L = scale_factor^L, which is where cv::resize
// (INTER_LINEAR, factor 1 / scale_factor per level) puts that pixel's centre.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "slam_frontend/features/orb_descriptor.h"

namespace dcslam {

struct OrbKeypoint {
  Eigen::Vector2f pt;     // Level-0 pixel, COLMAP convention.
  float angle_deg = 0.f;  // Orientation, [0, 360), x towards y (clockwise).
  float response = 0.f;   // FAST score.
  int octave = 0;         // Pyramid level.
  float size = 31.f;      // Patch diameter at level 0 (31 * scale(octave)).
};

struct OrbExtractorOptions {
  int max_num_features = 1000;
  double scale_factor = 1.2;
  int num_levels = 8;
  int initial_fast_threshold = 20;
  // Used for the cells where the initial threshold finds nothing.
  int min_fast_threshold = 7;
  int cell_size_px = 30;  // FAST cell size before the quadtree.
  // Keypoints keep this distance (level px) from the level's border; >= 16
  // keeps the radius-15 patch inside the image.
  int edge_threshold_px = 19;

  void Check() const;
};

struct ImagePyramid {           // Level 0 = input.
  std::vector<cv::Mat> levels;  // CV_8UC1.
  std::vector<double> scales;   // scale_factor^level (level-0 px per level px).
};

struct OrbFeatures {
  std::vector<OrbKeypoint> keypoints;
  std::vector<OrbDescriptor> descriptors;  // Same size.
  ImagePyramid pyramid;                    // Kept for stereo SAD refinement.
};

// Level L + 1 = cv::resize(level L, fx = fy = 1 / scale_factor, INTER_LINEAR),
// so level pixel centres map exactly by LevelPixelToImage. Level 0 is a copy
// of `gray` (CV_8UC1). Stops early when a level would be empty.
ImagePyramid BuildImagePyramid(const cv::Mat& gray, double scale_factor,
                               int num_levels);

// Level pixel index (or sub-pixel position in index units) <-> level-0
// COLMAP coordinates.
inline Eigen::Vector2f LevelPixelToImage(float x, float y, double scale) {
  return Eigen::Vector2f(static_cast<float>((x + 0.5) * scale),
                         static_cast<float>((y + 0.5) * scale));
}
inline Eigen::Vector2f ImageToLevelPixel(const Eigen::Vector2f& pt,
                                         double scale) {
  return Eigen::Vector2f(static_cast<float>(pt.x() / scale - 0.5),
                         static_cast<float>(pt.y() / scale - 0.5));
}

// The features-per-level budget of ORB-SLAM: a geometric series with ratio
// 1 / scale_factor summing to max_num_features (last level takes the rest).
std::vector<int> FeaturesPerLevel(const OrbExtractorOptions& options);

class OrbExtractor {
 public:
  explicit OrbExtractor(const OrbExtractorOptions& options);  // Check()s.

  // gray: CV_8UC1; throws dcslam::Error on empty / wrong type. Deterministic.
  // Keypoints are grouped by octave (ascending), row-major within a level.
  OrbFeatures Extract(const cv::Mat& gray) const;

  const OrbExtractorOptions& options() const { return options_; }
  const std::vector<double>& scales() const { return scales_; }  // Per level.
  // 1 / scale^2 per level (for chi2 weighting).
  const std::vector<double>& inv_sigma2() const { return inv_sigma2_; }

 private:
  OrbExtractorOptions options_;
  std::vector<int> features_per_level_;
  std::vector<double> scales_, inv_sigma2_;
};

}  // namespace dcslam
