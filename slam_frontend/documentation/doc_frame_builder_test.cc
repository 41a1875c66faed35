#include "slam_frontend/documentation/doc_frame_builder.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace dcslam {
namespace {

cv::Mat RandomTexture(int width, int height, uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat noise(height / 8, width / 8, CV_8UC1);
  for (int y = 0; y < noise.rows; ++y) {
    for (int x = 0; x < noise.cols; ++x) noise.at<uint8_t>(y, x) = rng() % 256;
  }
  cv::Mat texture;
  cv::resize(noise, texture, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  return texture;
}

Camera PinholeCamera(int width, int height) {
  return Camera::CreateFromModelName(1, "PINHOLE", 0.8 * width, width, height);
}

TEST(ProxyFactor, PowersOfTwoNearTheProxySize) {
  EXPECT_EQ(ProxyFactor(1280, 720, 1280), 1);
  EXPECT_EQ(ProxyFactor(960, 540, 1280), 1);
  EXPECT_EQ(ProxyFactor(1920, 1080, 1280), 2);
  EXPECT_EQ(ProxyFactor(2560, 1440, 1280), 2);
  EXPECT_EQ(ProxyFactor(4096, 2160, 1280), 4);
  EXPECT_EQ(ProxyFactor(1080, 1920, 1280), 2);  // Portrait.
}

// A full-resolution image whose 2x2 blocks are constant downsamples to the
// proxy exactly, so the builder's keypoints are the proxy's times two.
TEST(DocFrameBuilder, KeypointsAreInFullResolutionPixels) {
  const cv::Mat proxy = RandomTexture(1024, 576, 3);
  cv::Mat full;
  cv::resize(proxy, full, cv::Size(2048, 1152), 0, 0, cv::INTER_NEAREST);
  DocFeatureOptions options;
  options.extractor.max_num_features = 1500;
  const auto camera =
      MakeDocumentationCamera(PinholeCamera(2048, 1152), options);
  const DocFrameBuilder builder(camera, options);
  ASSERT_EQ(builder.factor(), 2);
  const SlamFrame frame = builder.Build(0, 0, full);
  const OrbFeatures reference = OrbExtractor(options.extractor).Extract(proxy);
  ASSERT_EQ(frame.size(), reference.keypoints.size());
  ASSERT_GT(frame.size(), 1000u);
  for (size_t i = 0; i < frame.size(); ++i) {
    const OrbKeypoint& kp = frame.features->keypoints[i];
    EXPECT_FLOAT_EQ(kp.pt.x(), 2.f * reference.keypoints[i].pt.x());
    EXPECT_FLOAT_EQ(kp.pt.y(), 2.f * reference.keypoints[i].pt.y());
    EXPECT_EQ(kp.octave, reference.keypoints[i].octave);
    EXPECT_EQ(frame.features->descriptors[i], reference.descriptors[i]);
    // PINHOLE: undistortion is the identity.
    EXPECT_FLOAT_EQ(frame.features->points[i].x(), kp.pt.x());
  }
  // Pixel thresholds follow the factor.
  EXPECT_DOUBLE_EQ(camera->scales[0], 2.0);
  EXPECT_NEAR(camera->scales[1], 2.4, 1e-12);
  EXPECT_NEAR(camera->inv_sigma2[0], 0.25, 1e-12);
  EXPECT_FALSE(camera->IsStereo());
}

TEST(DocFrameBuilder, NativeSizeImagesAreUsedAsTheyAre) {
  const cv::Mat image = RandomTexture(1280, 720, 5);
  const DocFeatureOptions options;
  const DocFrameBuilder builder(
      MakeDocumentationCamera(PinholeCamera(1280, 720), options), options);
  EXPECT_EQ(builder.factor(), 1);
  const OrbFeatures reference = OrbExtractor(options.extractor).Extract(image);
  const SlamFrame frame = builder.Build(0, 0, image);
  ASSERT_EQ(frame.size(), reference.keypoints.size());
  EXPECT_EQ(frame.features->keypoints[0].pt, reference.keypoints[0].pt);
}

TEST(DocFrameBuilder, BadImagesGiveWarningsAndNoFeatures) {
  const DocFeatureOptions options;
  const DocFrameBuilder builder(
      MakeDocumentationCamera(PinholeCamera(1280, 720), options), options);
  std::vector<std::string> warnings;
  const SlamFrame missing =
      builder.Build(3, 7, "/nonexistent/doc.jpg", &warnings);
  EXPECT_EQ(missing.size(), 0u);
  EXPECT_EQ(missing.index, 3u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("/nonexistent/doc.jpg"), std::string::npos);
  DocFeatureOptions bad;
  bad.proxy_long_side_px = 0;
  EXPECT_THROW(bad.Check(), Error);
}

}  // namespace
}  // namespace dcslam
