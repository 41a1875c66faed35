#include "importers/ground_texture/mip_texture.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

// Quantization of the sqrt-encoded 8-bit storage.
constexpr float kTol = 0.006f;

cv::Mat RandomImage(int width, int height, uint64_t seed) {
  cv::Mat image(height, width, CV_32FC3);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      image.at<cv::Vec3f>(j, i) = cv::Vec3f(u(rng), u(rng), u(rng));
    }
  }
  return image;
}

// Reference bilinear sample of a level image (texel centres at i + 0.5).
Eigen::Vector3f ReferenceBilinear(const cv::Mat& level, double x, double y,
                                  bool repeat) {
  const int w = level.cols, h = level.rows;
  const double fx = x - 0.5, fy = y - 0.5;
  const int ix = static_cast<int>(std::floor(fx)),
            iy = static_cast<int>(std::floor(fy));
  const double ax = fx - ix, ay = fy - iy;
  const auto texel = [&](int i, int j) {
    if (repeat) {
      i = ((i % w) + w) % w;
      j = ((j % h) + h) % h;
    } else {
      i = std::clamp(i, 0, w - 1);
      j = std::clamp(j, 0, h - 1);
    }
    const cv::Vec3f v = level.at<cv::Vec3f>(j, i);
    return Eigen::Vector3f(v[0], v[1], v[2]);
  };
  if (!repeat) {  // clamp-to-edge: the position is clamped to texel centres
    const double cx = std::clamp(fx, 0.0, w - 1.0),
                 cy = std::clamp(fy, 0.0, h - 1.0);
    const int jx = static_cast<int>(std::floor(cx)),
              jy = static_cast<int>(std::floor(cy));
    const float bx = static_cast<float>(cx - jx),
                by = static_cast<float>(cy - jy);
    return (1 - bx) * (1 - by) * texel(jx, jy) +
           bx * (1 - by) * texel(jx + 1, jy) +
           (1 - bx) * by * texel(jx, jy + 1) + bx * by * texel(jx + 1, jy + 1);
  }
  const float bx = static_cast<float>(ax), by = static_cast<float>(ay);
  return (1 - bx) * (1 - by) * texel(ix, iy) +
         bx * (1 - by) * texel(ix + 1, iy) + (1 - bx) * by * texel(ix, iy + 1) +
         bx * by * texel(ix + 1, iy + 1);
}

TEST(MipTexture, ConstantTextureSamplesConstant) {
  const cv::Mat image(23, 37, CV_32FC3, cv::Scalar(0.2, 0.4, 0.6));
  for (TextureWrap wrap : {TextureWrap::kRepeat, TextureWrap::kClamp}) {
    const MipTexture t = MipTexture::FromImage(image, wrap);
    EXPECT_EQ(t.level_width(t.num_levels() - 1), 1);
    EXPECT_EQ(t.level_height(t.num_levels() - 1), 1);
    for (double footprint : {0.1, 1.0, 1.7, 3.0, 20.0, 1e6}) {
      for (double u : {-50.3, 0.0, 3.7, 36.99, 80.0}) {
        const Eigen::Vector3f a = t.Sample(u, 0.25 * u + 1.0, footprint);
        EXPECT_NEAR(a.x(), 0.2f, kTol);
        EXPECT_NEAR(a.y(), 0.4f, kTol);
        EXPECT_NEAR(a.z(), 0.6f, kTol);
        const Eigen::Vector3f b = t.SampleAniso(
            u, 2.0, footprint, Eigen::Vector2d(1, 2), 5 * footprint);
        EXPECT_NEAR(b.y(), 0.4f, kTol);
      }
    }
  }
}

TEST(MipTexture, CheckerAveragesAtCoarseLevel) {
  cv::Mat image(2, 2, CV_32FC3, cv::Scalar(0, 0, 0));
  image.at<cv::Vec3f>(0, 0) = image.at<cv::Vec3f>(1, 1) = cv::Vec3f(1, 1, 1);
  const MipTexture t = MipTexture::FromImage(image, TextureWrap::kRepeat);
  ASSERT_EQ(t.num_levels(), 2);
  EXPECT_NEAR(t.Texel(1, 0, 0).x(), 0.5f, kTol);
  EXPECT_NEAR(t.Sample(0.5, 0.5, 2.0).x(), 0.5f, kTol);
  EXPECT_NEAR(t.Sample(0.5, 0.5, 1.0).x(), 1.0f, 1e-6);  // texel centre
  EXPECT_NEAR(t.Sample(1.5, 0.5, 1.0).x(), 0.0f, 1e-6);
  // Half way between the levels.
  EXPECT_NEAR(t.Sample(0.5, 0.5, std::sqrt(2.0)).x(), 0.75f, 0.01);
}

TEST(MipTexture, TexelCentreConvention) {
  cv::Mat image(4, 4, CV_32FC3);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i)
      image.at<cv::Vec3f>(j, i) = cv::Vec3f(0.1f * i, 0.2f * j, 0.5f);
  }
  const MipTexture t = MipTexture::FromImage(image, TextureWrap::kClamp);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3f s = t.Sample(i + 0.5, j + 0.5, 1.0);
      EXPECT_NEAR((s - t.Texel(0, i, j)).norm(), 0.0f, 1e-6) << i << " " << j;
      EXPECT_NEAR(s.x(), 0.1f * i, kTol);
      EXPECT_NEAR(s.y(), 0.2f * j, kTol);
    }
  }
  // On the border between texels 1 and 2 of row 0: their mean.
  EXPECT_NEAR(t.Sample(2.0, 0.5, 1.0).x(), 0.15f, kTol);
  // Clamp to edge: left of the first centre is texel 0.
  EXPECT_NEAR(t.Sample(-3.0, 0.5, 1.0).x(), 0.0f, 1e-6);
  EXPECT_NEAR(t.Sample(0.2, 0.5, 1.0).x(), 0.0f, 1e-6);
}

TEST(MipTexture, RepeatWrapsContinuouslyAcrossTheBorder) {
  for (const cv::Size size : {cv::Size(16, 16), cv::Size(15, 13)}) {
    const MipTexture t = MipTexture::FromImage(
        RandomImage(size.width, size.height, 3), TextureWrap::kRepeat);
    const double w = size.width;
    for (double v : {0.5, 3.3, 7.9}) {
      // Exactly periodic, at any footprint.
      for (double footprint : {1.0, 2.5, 6.0}) {
        const Eigen::Vector3f a = t.Sample(2.3, v, footprint);
        const Eigen::Vector3f b =
            t.Sample(2.3 + 3 * w, v + size.height, footprint);
        const Eigen::Vector3f c = t.Sample(2.3 - 5 * w, v, footprint);
        EXPECT_LT((a - b).norm(), 1e-4);
        EXPECT_LT((a - c).norm(), 1e-4);
      }
      // On the border: the mean of the last and the first texel.
      const int row = static_cast<int>(v);
      const Eigen::Vector3f expect =
          0.5f * (t.Texel(0, size.width - 1, row) + t.Texel(0, 0, row));
      EXPECT_LT((t.Sample(0.0, row + 0.5, 1.0) - expect).norm(), 0.01);
      EXPECT_LT((t.Sample(w, row + 0.5, 1.0) - expect).norm(), 0.01);
      // Continuous: tiny steps across the border change little.
      EXPECT_LT(
          (t.Sample(w - 1e-3, v, 1.0) - t.Sample(w + 1e-3, v, 1.0)).norm(),
          0.01);
    }
  }
}

TEST(MipTexture, MatchesReferenceBilinearPerLevel) {
  for (const cv::Size size :
       {cv::Size(32, 32), cv::Size(15, 13), cv::Size(40, 24)}) {
    for (TextureWrap wrap : {TextureWrap::kRepeat, TextureWrap::kClamp}) {
      const MipTexture t =
          MipTexture::FromImage(RandomImage(size.width, size.height, 7), wrap);
      std::mt19937_64 rng(11);
      std::uniform_real_distribution<double> u(-2.0 * size.width,
                                               3.0 * size.width);
      for (int level = 0; level < t.num_levels(); ++level) {
        const cv::Mat image = t.LevelImage(level);
        const double sx = static_cast<double>(t.level_width(level)) / t.width();
        const double sy =
            static_cast<double>(t.level_height(level)) / t.height();
        for (int k = 0; k < 50; ++k) {
          const double x = u(rng), y = u(rng);
          const Eigen::Vector3f ref = ReferenceBilinear(
              image, x * sx, y * sy, wrap == TextureWrap::kRepeat);
          // Footprint 2^level selects exactly this level.
          const Eigen::Vector3f got = t.Sample(x, y, std::pow(2.0, level));
          EXPECT_LT((got - ref).cwiseAbs().maxCoeff(), 0.01)
              << size << " level " << level << " at " << x << ", " << y;
          EXPECT_LT((t.SampleLevel(level, x, y) - ref).cwiseAbs().maxCoeff(),
                    0.01);
        }
      }
    }
  }
}

TEST(MipTexture, OddSizesBuildAnAreaPreservingPyramid) {
  const cv::Mat image = RandomImage(5, 3, 5);
  const MipTexture t = MipTexture::FromImage(image, TextureWrap::kRepeat);
  ASSERT_EQ(t.num_levels(), 3);
  EXPECT_EQ(t.level_width(1), 2);
  EXPECT_EQ(t.level_height(1), 1);
  const cv::Scalar mean0 = cv::mean(t.LevelImage(0));
  for (int level = 1; level < t.num_levels(); ++level) {
    const cv::Scalar mean = cv::mean(t.LevelImage(level));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], mean0[c], 0.01) << level;
  }
}

TEST(MipTexture, AnisotropicEqualsIsotropicAtRatioOne) {
  const MipTexture t =
      MipTexture::FromImage(RandomImage(64, 48, 9), TextureWrap::kRepeat);
  for (double f : {0.5, 1.0, 3.0, 7.5}) {
    for (double u : {1.3, 40.2, -7.7}) {
      const Eigen::Vector3f iso = t.Sample(u, 0.7 * u, f);
      EXPECT_EQ(iso,
                t.SampleAniso(u, 0.7 * u, f, Eigen::Vector2d(0.6, 0.8), f));
      EXPECT_EQ(iso,
                t.SampleAniso(u, 0.7 * u, f, Eigen::Vector2d(1, 0), 0.5 * f));
      // No direction: isotropic over the larger footprint.
      EXPECT_EQ(t.Sample(u, 0.7 * u, 4 * f),
                t.SampleAniso(u, 0.7 * u, f, Eigen::Vector2d::Zero(), 4 * f));
    }
  }
}

TEST(MipTexture, AnisotropicBlursAlongTheMajorAxisOnly) {
  // Vertical stripes, period 4 texels in u.
  cv::Mat image(64, 64, CV_32FC3);
  for (int j = 0; j < 64; ++j) {
    for (int i = 0; i < 64; ++i) {
      const float v = (i % 4) < 2 ? 0.9f : 0.1f;
      image.at<cv::Vec3f>(j, i) = cv::Vec3f(v, v, v);
    }
  }
  const MipTexture t = MipTexture::FromImage(image, TextureWrap::kRepeat);
  double spread_across = 0, spread_along = 0;
  for (int k = 0; k < 16; ++k) {
    const double u = 0.5 + k * 0.25, v = 10.5;
    // Footprint long across the stripes (along u): averages them out.
    spread_across = std::max(
        spread_across,
        std::abs(t.SampleAniso(u, v, 1.0, Eigen::Vector2d(1, 0), 4.0).x() -
                 0.5));
    // Long along the stripes (along v): keeps them.
    spread_along = std::max(
        spread_along,
        std::abs(t.SampleAniso(u, v, 1.0, Eigen::Vector2d(0, 1), 4.0).x() -
                 0.5));
  }
  EXPECT_LT(spread_across, 0.1);
  EXPECT_GT(spread_along, 0.3);
}

TEST(MipTexture, RejectsBadImages) {
  EXPECT_THROW(MipTexture::FromImage(cv::Mat(), TextureWrap::kRepeat), Error);
  EXPECT_THROW(
      MipTexture::FromImage(cv::Mat(4, 4, CV_8UC1), TextureWrap::kRepeat),
      Error);
  const MipTexture t = MipTexture::FromImage(
      cv::Mat(4, 4, CV_8UC3, cv::Scalar(255, 0, 51)), TextureWrap::kClamp);
  EXPECT_NEAR(t.Sample(1, 1, 1).x(), 1.0f, 1e-6);  // 8-bit input is value / 255
  EXPECT_NEAR(t.Sample(1, 1, 1).z(), 0.2f, kTol);
  EXPECT_THROW(t.Texel(0, 4, 0), Error);
  EXPECT_THROW(t.SampleLevel(9, 0, 0), Error);
  // Non-finite coordinates and footprints give finite values, no crash.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(t.Sample(nan, 1, 1).allFinite());
  EXPECT_TRUE(t.Sample(1, inf, nan).allFinite());
  EXPECT_TRUE(t.SampleAniso(1e300, -1e300, inf, Eigen::Vector2d(nan, 1), inf)
                  .allFinite());
}

TEST(MipTexture, FromTilesDoesNotDependOnThreads) {
  const cv::Mat image = RandomImage(100, 70, 13);
  const auto render = [&](const cv::Rect& rect, cv::Mat* rgb) {
    image(rect).copyTo(*rgb);
  };
  const MipTexture a =
      MipTexture::FromTiles(100, 70, TextureWrap::kRepeat, 16, 1, render);
  const MipTexture b =
      MipTexture::FromTiles(100, 70, TextureWrap::kRepeat, 16, 3, render);
  for (int level = 0; level < a.num_levels(); ++level) {
    EXPECT_EQ(cv::norm(a.LevelImage(level), b.LevelImage(level), cv::NORM_INF),
              0.0);
  }
  EXPECT_THROW(MipTexture::FromTiles(
                   100, 70, TextureWrap::kRepeat, 16, 2,
                   [](const cv::Rect&, cv::Mat*) { DCSLAM_THROW("boom"); }),
               Error);
}

}  // namespace
}  // namespace dcslam
