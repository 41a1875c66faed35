#include "slam_frontend/documentation/doc_frame_builder.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/util/check.h"

namespace dcslam {

void DocFeatureOptions::Check() const {
  DCSLAM_CHECK(proxy_long_side_px >= 64,
               "Documentation.proxy_long_side_px must be >= 64");
  extractor.Check();
}

int ProxyFactor(int width, int height, int proxy_long_side_px) {
  const double ratio =
      static_cast<double>(std::max(width, height)) / proxy_long_side_px;
  if (ratio <= std::sqrt(2.0)) return 1;
  return 1 << static_cast<int>(std::lround(std::log2(ratio)));
}

std::shared_ptr<const SlamCamera> MakeDocumentationCamera(
    const Camera& camera, const DocFeatureOptions& options) {
  options.Check();
  auto slam = std::make_shared<SlamCamera>();
  slam->camera = camera;
  slam->width = static_cast<int>(camera.width);
  slam->height = static_cast<int>(camera.height);
  slam->pinhole.fx = camera.FocalLengthX();
  slam->pinhole.fy = camera.FocalLengthY();
  slam->pinhole.cx = camera.PrincipalPointX();
  slam->pinhole.cy = camera.PrincipalPointY();
  slam->pinhole.baseline_m = 0.0;
  slam->min_x = slam->min_y = 0.f;
  slam->max_x = static_cast<float>(camera.width);
  slam->max_y = static_cast<float>(camera.height);
  const int factor =
      ProxyFactor(slam->width, slam->height, options.proxy_long_side_px);
  const OrbExtractor orb(options.extractor);
  slam->scale_factor = options.extractor.scale_factor;
  for (double scale : orb.scales()) {
    slam->scales.push_back(scale * factor);
    slam->inv_sigma2.push_back(1.0 / (scale * factor * scale * factor));
  }
  return slam;
}

DocFrameBuilder::DocFrameBuilder(std::shared_ptr<const SlamCamera> camera,
                                 const DocFeatureOptions& options)
    : camera_(std::move(camera)),
      factor_(ProxyFactor(camera_->width, camera_->height,
                          options.proxy_long_side_px)),
      extractor_(options.extractor) {}

SlamFrame DocFrameBuilder::Build(uint64_t index, int64_t timestamp_ns,
                                 const std::string& path,
                                 std::vector<std::string>* warnings) const {
  cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (gray.empty()) {
    warnings->push_back("cannot read documentation image " + path);
  } else if (gray.cols != camera_->width || gray.rows != camera_->height) {
    warnings->push_back(
        "documentation image " + path + " is " + std::to_string(gray.cols) +
        "x" + std::to_string(gray.rows) + ", expected " +
        std::to_string(camera_->width) + "x" + std::to_string(camera_->height));
    gray = cv::Mat();
  }
  return Build(index, timestamp_ns, gray);
}

SlamFrame DocFrameBuilder::Build(uint64_t index, int64_t timestamp_ns,
                                 const cv::Mat& gray_full) const {
  SlamFrame frame;
  frame.index = index;
  frame.timestamp_ns = timestamp_ns;
  frame.camera = camera_;
  OrbFeatures features;
  if (!gray_full.empty()) {
    cv::Mat proxy = gray_full;
    if (factor_ > 1) {
      // Area averaging over factor x factor blocks: proxy pixel i covers
      // full pixels [i f, (i + 1) f), so centres map by x_full = f x_proxy.
      const int w = gray_full.cols / factor_;
      const int h = gray_full.rows / factor_;
      cv::resize(gray_full(cv::Rect(0, 0, w * factor_, h * factor_)), proxy,
                 cv::Size(w, h), 0, 0, cv::INTER_AREA);
    }
    features = extractor_.Extract(proxy);
    const float f = static_cast<float>(factor_);
    for (OrbKeypoint& kp : features.keypoints) {
      kp.pt *= f;
      kp.size *= f;
    }
    features.pyramid = ImagePyramid();  // Not needed past extraction.
  }
  frame.features = MakeFrameFeatures(*camera_, features, {}, {});
  frame.ResetMatches();
  return frame;
}

}  // namespace dcslam
