#include "slam_frontend/localization/frame_builder.h"

#include <future>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/util/timer.h"

namespace dcslam {

FrameBuilder::FrameBuilder(std::shared_ptr<const SlamCamera> camera,
                           const OrbExtractorOptions& extractor,
                           const StereoMatcherOptions& stereo,
                           bool parallel_stereo)
    : camera_(std::move(camera)),
      extractor_(extractor),
      stereo_(stereo),
      parallel_stereo_(parallel_stereo) {
  stereo_.Check();
}

cv::Mat FrameBuilder::LoadGray(const std::string& path, const char* side,
                               std::vector<std::string>* warnings) const {
  if (path.empty()) return cv::Mat();
  cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) {
    warnings->push_back(std::string("cannot read ") + side + " image " + path);
    return cv::Mat();
  }
  if (image.cols != camera_->width || image.rows != camera_->height) {
    warnings->push_back(std::string(side) + " image " + path + " is " +
                        std::to_string(image.cols) + "x" +
                        std::to_string(image.rows) + ", expected " +
                        std::to_string(camera_->width) + "x" +
                        std::to_string(camera_->height) + "; skipped");
    return cv::Mat();
  }
  return image;
}

SlamFrame FrameBuilder::Build(uint64_t index, const StereoImagePair& pair,
                              std::vector<std::string>* warnings,
                              StageTimer* timer) const {
  Timer load;
  const cv::Mat left = LoadGray(pair.left_path, "left", warnings);
  const cv::Mat right =
      left.empty() ? cv::Mat() : LoadGray(pair.right_path, "right", warnings);
  if (timer) timer->Add("image_loading", load.ElapsedMs());
  return Build(index, pair.timestamp_ns, left, right, warnings, timer);
}

SlamFrame FrameBuilder::Build(uint64_t index, int64_t timestamp_ns,
                              const cv::Mat& left, const cv::Mat& right,
                              std::vector<std::string>* warnings,
                              StageTimer* timer) const {
  SlamFrame frame;
  frame.index = index;
  frame.timestamp_ns = timestamp_ns;
  frame.camera = camera_;
  if (left.empty()) {
    frame.features = MakeFrameFeatures(*camera_, OrbFeatures{}, {}, {});
    frame.ResetMatches();
    return frame;
  }
  Timer extraction;
  OrbFeatures right_features;
  std::future<OrbFeatures> right_future;
  if (!right.empty() && parallel_stereo_) {
    right_future = std::async(std::launch::async,
                              [&] { return extractor_.Extract(right); });
  }
  OrbFeatures left_features = extractor_.Extract(left);
  if (right_future.valid()) {
    right_features = right_future.get();
  } else if (!right.empty()) {
    right_features = extractor_.Extract(right);
  }
  if (timer) timer->Add("extraction", extraction.ElapsedMs());

  Timer stereo;
  StereoMatches matches;
  if (!right.empty() && camera_->IsStereo()) {
    matches = MatchStereo(left_features, right_features, camera_->pinhole.fx,
                          camera_->pinhole.baseline_m, stereo_);
  }
  if (timer) timer->Add("stereo_matching", stereo.ElapsedMs());
  if (left_features.keypoints.empty() && warnings != nullptr) {
    warnings->push_back("no features in frame " + std::to_string(index) +
                        " (t=" + std::to_string(timestamp_ns) +
                        " ns): black or featureless image");
  }
  frame.features = MakeFrameFeatures(*camera_, left_features, matches.u_right,
                                     matches.depth);
  frame.ResetMatches();
  return frame;
}

}  // namespace dcslam
