// Turns a stereo image pair into a tracking SlamFrame: image loading, ORB
// extraction on both images, stereo matching and keypoint undistortion.
// Bad input (unreadable, wrong size, missing right image) never throws: it
// yields a frame with fewer or no features and a warning.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "slam_frontend/features/orb_extractor.h"
#include "slam_frontend/features/stereo_matcher.h"
#include "slam_frontend/localization/stage_timer.h"
#include "slam_frontend/map/frame.h"

namespace dcslam {

struct StereoImagePair {
  int64_t timestamp_ns = 0;
  std::string left_path;
  std::string right_path;  // Empty when the right image is missing.
};

class FrameBuilder {
 public:
  // `parallel_stereo` extracts the right image in a second thread.
  FrameBuilder(std::shared_ptr<const SlamCamera> camera,
               const OrbExtractorOptions& extractor,
               const StereoMatcherOptions& stereo,
               bool parallel_stereo = false);

  // Thread-compatible: one builder per thread, or serialize calls.
  SlamFrame Build(uint64_t index, const StereoImagePair& pair,
                  std::vector<std::string>* warnings, StageTimer* timer) const;
  // From images already in memory (tests); `right` may be empty.
  SlamFrame Build(uint64_t index, int64_t timestamp_ns, const cv::Mat& left,
                  const cv::Mat& right, std::vector<std::string>* warnings,
                  StageTimer* timer) const;

  const OrbExtractor& extractor() const { return extractor_; }

 private:
  cv::Mat LoadGray(const std::string& path, const char* side,
                   std::vector<std::string>* warnings) const;

  std::shared_ptr<const SlamCamera> camera_;
  OrbExtractor extractor_;
  StereoMatcherOptions stereo_;
  bool parallel_stereo_;
};

}  // namespace dcslam
