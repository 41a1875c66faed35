// The pixel convention end to end: Gaussian blobs drawn at known sub-pixel
// COLMAP positions (pixel centres at +0.5) and at sizes that put them on
// every pyramid level are reported at their centres, without bias.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "slam_frontend/features/orb_extractor.h"

namespace dcslam {
namespace {

struct Blob {
  Eigen::Vector2d center;  // COLMAP px.
  double sigma;            // Level-0 px.
  int level;               // Where sigma is 1.1 level px.
};

cv::Mat DrawBlobs(int width, int height, const std::vector<Blob>& blobs) {
  cv::Mat image(height, width, CV_32FC1, cv::Scalar(40));
  for (const Blob& b : blobs) {
    const int r = static_cast<int>(std::ceil(4 * b.sigma));
    const int cx = static_cast<int>(b.center.x()),
              cy = static_cast<int>(b.center.y());
    for (int y = std::max(0, cy - r); y <= std::min(height - 1, cy + r); ++y) {
      for (int x = std::max(0, cx - r); x <= std::min(width - 1, cx + r); ++x) {
        const Eigen::Vector2d d = Eigen::Vector2d(x + 0.5, y + 0.5) - b.center;
        image.at<float>(y, x) += static_cast<float>(
            180.0 * std::exp(-d.squaredNorm() / (2 * b.sigma * b.sigma)));
      }
    }
  }
  cv::Mat out;
  image.convertTo(out, CV_8UC1);
  return out;
}

TEST(OrbPixelConvention, BlobsAreReportedAtTheirCentresOnEveryLevel) {
  constexpr int kWidth = 1280, kHeight = 720, kSpacing = 40;
  OrbExtractorOptions options;
  options.max_num_features = 50000;  // Keep every corner.
  const OrbExtractor extractor(options);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> offset(-0.5, 0.5);
  std::vector<Blob> blobs;
  int k = 0;
  for (int y = kSpacing; y + kSpacing <= kHeight; y += kSpacing) {
    for (int x = kSpacing; x + kSpacing <= kWidth; x += kSpacing, ++k) {
      const int level = k % options.num_levels;
      const double s = extractor.scales()[level];
      blobs.push_back({Eigen::Vector2d(x + offset(rng) * kSpacing * 0.2,
                                       y + offset(rng) * kSpacing * 0.2),
                       1.1 * s, level});
    }
  }
  const OrbFeatures f = extractor.Extract(DrawBlobs(kWidth, kHeight, blobs));

  // Per octave: signed error of detections near a blob, in level px. Only
  // octaves where the blob is sharp (sigma 0.9 - 1.3 level px) count: wider
  // blobs have flat FAST score plateaus, narrower ones are aliased.
  const int levels = options.num_levels;
  std::vector<Eigen::Vector2d> sum(levels, Eigen::Vector2d::Zero());
  std::vector<double> max_error(levels, 0.0);
  std::vector<int> within(levels, 0);  // Both axes within 0.6 level px.
  std::vector<int> count(levels, 0);
  std::vector<bool> found(blobs.size(), false);
  for (const OrbKeypoint& kp : f.keypoints) {
    const double s = extractor.scales()[kp.octave];
    for (size_t b = 0; b < blobs.size(); ++b) {
      if (std::abs(kp.octave - blobs[b].level) > 1) continue;
      const Eigen::Vector2d e = (kp.pt.cast<double>() - blobs[b].center) / s;
      if (e.norm() > 1.5) continue;
      sum[kp.octave] += e;
      max_error[kp.octave] =
          std::max(max_error[kp.octave], e.cwiseAbs().maxCoeff());
      ++count[kp.octave];
      within[kp.octave] += e.cwiseAbs().maxCoeff() <= 0.6;
      found[b] = true;
    }
  }
  int num_found = 0;
  for (const bool b : found) num_found += b;
  EXPECT_GT(num_found, 0.95 * blobs.size());
  for (int l = 0; l < levels; ++l) {
    const Eigen::Vector2d mean = sum[l] / std::max(1, count[l]);
    std::cout << "octave " << l << ": " << count[l]
              << " detections, mean error (" << mean.x() << ", " << mean.y()
              << ") level px, within 0.6 px "
              << static_cast<double>(within[l]) / std::max(1, count[l])
              << ", max |error| " << max_error[l] << "\n";
    ASSERT_GE(count[l], 40) << "octave " << l;
    // cv::KeyPoint's convention (x_L * s) would be off by -0.5 (s - 1) / s
    // level px: 0.15 at octave 2, 0.36 at octave 7.
    EXPECT_LT(std::abs(mean.x()), 0.08) << "octave " << l;
    EXPECT_LT(std::abs(mean.y()), 0.08) << "octave " << l;
    // The nearest pixel centre is within 0.5 px per axis.
    EXPECT_GT(within[l], 0.95 * count[l]) << "octave " << l;
  }
}

}  // namespace
}  // namespace dcslam
