// Features of documentation images: ORB on a downscaled proxy (long side
// near DocFeatureOptions::proxy_long_side_px, by a power-of-two factor so
// proxy pixels tile full-resolution pixels exactly), with keypoints stored
// in full-resolution COLMAP pixel coordinates. Every pixel threshold of the
// SLAM (search radii, chi2 sigmas) is therefore in full-resolution pixels.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "slam_frontend/features/orb_extractor.h"
#include "slam_frontend/map/frame.h"

namespace dcslam {

struct DocFeatureOptions {
  int proxy_long_side_px = 1280;
  OrbExtractorOptions extractor;
  void Check() const;
};

// 1 for images up to ~1.4x the proxy size, else the power of two that
// brings the long side closest to it (4096 -> 4, 2560 -> 2).
int ProxyFactor(int width, int height, int proxy_long_side_px);

// The monocular SLAM camera of a full-resolution documentation camera:
// its pinhole part, no baseline, and the pyramid scales times the factor.
std::shared_ptr<const SlamCamera> MakeDocumentationCamera(
    const Camera& camera, const DocFeatureOptions& options);

class DocFrameBuilder {
 public:
  DocFrameBuilder(std::shared_ptr<const SlamCamera> camera,
                  const DocFeatureOptions& options);

  int factor() const { return factor_; }
  // An unreadable or mis-sized image gives a frame without features and a
  // warning, never an exception.
  SlamFrame Build(uint64_t index, int64_t timestamp_ns, const std::string& path,
                  std::vector<std::string>* warnings) const;
  SlamFrame Build(uint64_t index, int64_t timestamp_ns,
                  const cv::Mat& gray_full) const;

 private:
  std::shared_ptr<const SlamCamera> camera_;
  int factor_;
  OrbExtractor extractor_;
};

}  // namespace dcslam
