#include "importers/ground_texture/ground_texture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/testing.h"
#include "colmap_ext/util/timer.h"

namespace dcslam {
namespace {

// Small near extents keep the marsh and random textures fast to build.
GroundTextureOptions SmallOptions(GroundScene scene, uint64_t seed = 1) {
  GroundTextureOptions o = GroundTextureOptions::ForScene(scene);
  o.seed = seed;
  o.near_extent_m = 2.0;
  return o;
}

// For the forward camera's scales (5-10 mm/px over 640 x 360, i.e. up to
// 6.4 x 3.6 m): a near square that holds such a view, at 3 mm texels to
// stay fast (at 5 and 10 mm/px the ORB counts match the 1 mm texture's to
// within ~10 %; avoid 2.5 mm, whose texels align with the pixels and give
// inflated counts).
GroundTextureOptions ForwardOptions(GroundScene scene) {
  GroundTextureOptions o = GroundTextureOptions::ForScene(scene);
  o.texel_size_m = 0.003;
  o.near_extent_m = 6.6;
  o.blend_band_m = 0.1;
  return o;
}

// Generated once per suite (each takes 0.3-1.5 s).
class GroundTextureTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    lawn_ = std::make_unique<GroundTexture>(GroundTexture::Create(
        GroundTextureOptions::ForScene(GroundScene::kLawn)));
    marsh_ = std::make_unique<GroundTexture>(
        GroundTexture::Create(SmallOptions(GroundScene::kMarsh)));
    random_ = std::make_unique<GroundTexture>(
        GroundTexture::Create(SmallOptions(GroundScene::kRandom)));
    forward_marsh_ = std::make_unique<GroundTexture>(
        GroundTexture::Create(ForwardOptions(GroundScene::kMarsh)));
    forward_random_ = std::make_unique<GroundTexture>(
        GroundTexture::Create(ForwardOptions(GroundScene::kRandom)));
    std::printf(
        "generation: lawn %.2f s, marsh %.2f s, random %.2f s (2 m near); "
        "marsh %.2f s, random %.2f s (6.6 m near at 3 mm)\n",
        lawn_->generation_seconds(), marsh_->generation_seconds(),
        random_->generation_seconds(), forward_marsh_->generation_seconds(),
        forward_random_->generation_seconds());
  }
  static void TearDownTestSuite() {
    lawn_.reset();
    marsh_.reset();
    random_.reset();
    forward_marsh_.reset();
    forward_random_.reset();
  }
  static std::unique_ptr<GroundTexture> lawn_, marsh_, random_;
  static std::unique_ptr<GroundTexture> forward_marsh_, forward_random_;
};
std::unique_ptr<GroundTexture> GroundTextureTest::lawn_;
std::unique_ptr<GroundTexture> GroundTextureTest::marsh_;
std::unique_ptr<GroundTexture> GroundTextureTest::random_;
std::unique_ptr<GroundTexture> GroundTextureTest::forward_marsh_;
std::unique_ptr<GroundTexture> GroundTextureTest::forward_random_;

// Luminance patch (n x n samples, `step` m apart) with its lower-left
// corner at (x, y).
cv::Mat Patch(const GroundTexture& g, double x, double y, int n, double step) {
  cv::Mat patch(n, n, CV_32F);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3f a = g.Albedo(x + i * step, y + j * step, step);
      patch.at<float>(j, i) =
          0.2126f * a.x() + 0.7152f * a.y() + 0.0722f * a.z();
    }
  }
  return patch;
}

// Half the 10-90 % luminance spread relative to the median: the typical
// +- contrast, robust to a few bright flowers or stones.
double Contrast(const cv::Mat& patch) {
  std::vector<float> v(patch.begin<float>(), patch.end<float>());
  std::sort(v.begin(), v.end());
  const auto q = [&](double f) {
    return v[static_cast<size_t>(f * (v.size() - 1))];
  };
  return 0.5 * (q(0.9) - q(0.1)) / std::max(q(0.5), 1e-6f);
}

double Ncc(const cv::Mat& a, const cv::Mat& b) {
  cv::Scalar ma, sa, mb, sb;
  cv::meanStdDev(a, ma, sa);
  cv::meanStdDev(b, mb, sb);
  const cv::Mat da = a - ma[0], db = b - mb[0];
  return cv::mean(da.mul(db))[0] / std::max(sa[0] * sb[0], 1e-12);
}

// ORB keypoints (FAST threshold 20) of an orthographic view; exposure <= 0
// brings the mean to 0.2 (see AlbedoToSrgb8).
int OrbKeypoints(const GroundTexture& g, const Eigen::Vector2d& center,
                 int width, int height, double m_per_px,
                 double exposure = 0.0) {
  const cv::Mat image = AlbedoToSrgb8(
      RenderGroundAlbedo(g, center, width, height, m_per_px), exposure);
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  const auto orb =
      cv::ORB::create(20000, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, 20);
  std::vector<cv::KeyPoint> keypoints;
  orb->detect(gray, keypoints);
  return static_cast<int>(keypoints.size());
}

TEST(GroundScene, NamesRoundTripAndBadNamesThrow) {
  for (GroundScene s :
       {GroundScene::kLawn, GroundScene::kMarsh, GroundScene::kRandom}) {
    EXPECT_EQ(GroundSceneFromName(GroundSceneName(s)), s);
  }
  try {
    GroundSceneFromName("meadow");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lawn, marsh, random"),
              std::string::npos);
  }
}

TEST(GroundTextureOptions, CheckRejectsBadOptions) {
  for (GroundScene s :
       {GroundScene::kLawn, GroundScene::kMarsh, GroundScene::kRandom}) {
    EXPECT_NO_THROW(GroundTextureOptions::ForScene(s).Check());
  }
  EXPECT_NO_THROW(GroundTextureOptions().Check());
  const auto bad = [](auto mutate) {
    GroundTextureOptions o =
        GroundTextureOptions::ForScene(GroundScene::kMarsh);
    mutate(&o);
    EXPECT_THROW(o.Check(), Error);
  };
  bad([](GroundTextureOptions* o) { o->texel_size_m = 0.0; });
  bad([](GroundTextureOptions* o) { o->texel_size_m = std::nan(""); });
  bad([](GroundTextureOptions* o) { o->variation = 0.8; });
  bad([](GroundTextureOptions* o) { o->variation = -0.1; });
  bad([](GroundTextureOptions* o) { o->num_threads = 0; });
  bad([](GroundTextureOptions* o) { o->tile_size_m = 0.001; });
  bad([](GroundTextureOptions* o) { o->near_extent_m = -1.0; });
  bad([](GroundTextureOptions* o) {
    o->near_extent_m = 40.0;
  });  // 40000 texels
  bad([](GroundTextureOptions* o) { o->blend_band_m = 4.0; });
  bad([](GroundTextureOptions* o) { o->far_texel_size_m = 0.0; });
  bad([](GroundTextureOptions* o) { o->far_tile_size_m = 0.01; });
  bad([](GroundTextureOptions* o) { o->scene = static_cast<GroundScene>(7); });
  EXPECT_THROW(GroundTexture::Create([] {
                 GroundTextureOptions o;
                 o.variation = 2;
                 return o;
               }()),
               Error);
}

TEST(GroundTexture, DeterministicForASeedAndThreadCount) {
  for (GroundScene scene :
       {GroundScene::kLawn, GroundScene::kMarsh, GroundScene::kRandom}) {
    GroundTextureOptions o = SmallOptions(scene, 5);
    o.near_extent_m = 0.5;
    o.tile_size_m = scene == GroundScene::kLawn ? 0.125 : 0.6;
    o.blend_band_m = 0.1;
    GroundTextureOptions one = o;
    one.num_threads = 1;
    GroundTextureOptions other = o;
    other.seed = 6;
    const GroundTexture a = GroundTexture::Create(o);
    const GroundTexture b = GroundTexture::Create(one);
    const GroundTexture c = GroundTexture::Create(other);
    const cv::Mat pa = Patch(a, -0.3, -0.2, 64, 0.005);
    EXPECT_EQ(cv::norm(pa, Patch(b, -0.3, -0.2, 64, 0.005), cv::NORM_INF), 0.0)
        << GroundSceneName(scene);
    EXPECT_GT(cv::norm(pa, Patch(c, -0.3, -0.2, 64, 0.005), cv::NORM_INF), 0.01)
        << GroundSceneName(scene);
  }
}

TEST_F(GroundTextureTest, LawnRepeatsWithItsPeriod) {
  const double p = lawn_->tile_period_m();
  EXPECT_DOUBLE_EQ(p, 0.5);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const double x = -3.0 + 0.031 * k, y = 1.7 - 0.017 * k;
    const Eigen::Vector3f a = lawn_->Albedo(x, y, 0.0005);
    const Eigen::Vector3f b = lawn_->Albedo(x + p, y, 0.0005);
    const Eigen::Vector3f c = lawn_->Albedo(x, y - 3 * p, 0.0005);
    for (int ch = 0; ch < 3; ++ch) {
      // Only the slow modulation differs: +-variation, with hue 1.6 x.
      const float limit = 3.5f * 0.05f * std::max(a[ch], 0.002f) + 0.001f;
      EXPECT_LE(std::abs(a[ch] - b[ch]), limit);
      EXPECT_LE(std::abs(a[ch] - c[ch]), limit);
      worst = std::max<double>(
          worst, std::abs(a[ch] - b[ch]) / std::max(a[ch], 0.002f));
    }
  }
  std::printf("lawn: worst relative difference one period apart %.3f\n", worst);
  // Patches one period apart correlate (SfM matches them), others do not.
  const cv::Mat p0 = Patch(*lawn_, 0.8, -1.1, 64, 0.0005);
  const cv::Mat p1 = Patch(*lawn_, 0.8 + p, -1.1, 64, 0.0005);
  const cv::Mat p2 = Patch(*lawn_, 0.8 + 3 * p, -1.1 + 2 * p, 64, 0.0005);
  const cv::Mat q = Patch(*lawn_, 0.9, -1.0, 64, 0.0005);
  std::printf(
      "lawn NCC: one period %.3f, (3, 2) periods %.3f, elsewhere %.3f\n",
      Ncc(p0, p1), Ncc(p0, p2), Ncc(p0, q));
  EXPECT_GT(Ncc(p0, p1), 0.9);
  EXPECT_GT(Ncc(p0, p2), 0.9);
  EXPECT_LT(std::abs(Ncc(p0, q)), 0.5);
}

TEST_F(GroundTextureTest, RandomPatchesAreDistinct) {
  // 32 mm patches at 1 mm on a grid 0.15 m apart.
  std::vector<cv::Mat> patches;
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      patches.push_back(
          Patch(*random_, -0.6 + 0.15 * i, -0.5 + 0.15 * j, 32, 0.001));
    }
  }
  double sum = 0;
  int n = 0;
  for (size_t a = 0; a < patches.size(); ++a) {
    for (size_t b = a + 1; b < patches.size(); ++b) {
      sum += std::abs(Ncc(patches[a], patches[b]));
      ++n;
    }
  }
  std::printf("random: mean |NCC| of %d patch pairs %.3f\n", n, sum / n);
  EXPECT_LT(sum / n, 0.5);
}

TEST_F(GroundTextureTest, EveryScenesIsFeatureRich) {
  const auto orb = [](const GroundTexture& g) {
    return OrbKeypoints(g, {0.0, 0.0}, 1280, 720, 0.001);
  };
  const int lawn = orb(*lawn_), marsh = orb(*marsh_), random = orb(*random_);
  std::printf(
      "ORB keypoints (1280x720 at 1 mm, FAST 20): lawn %d, marsh %d, random "
      "%d\n",
      lawn, marsh, random);
  EXPECT_GT(lawn, 3000);
  EXPECT_GT(marsh, 3000);
  EXPECT_GT(random, 3000);
}

// The forward camera sees the ground at 3-15 mm per pixel, where the fine
// texture averages out: 1-30 cm structure must remain. Exposure as in the
// simulator, where the tags' white paper limits it: pixel = 1.15 x albedo
// (ground at sRGB 65-85), so FAST needs about +-50 % local contrast. Before
// the mid-scale structure the lawn gave 176 and 0 keypoints here.
TEST_F(GroundTextureTest, MidScaleStructureIsTrackableAtForwardScales) {
  constexpr double kTagLimitedExposure = 1.15;
  const std::pair<const char*, const GroundTexture*> scenes[] = {
      {"lawn", lawn_.get()},
      {"marsh", forward_marsh_.get()},
      {"random", forward_random_.get()}};
  for (const auto& [name, g] : scenes) {
    for (const double m_per_px : {0.005, 0.010}) {
      int worst = 1 << 30;
      for (const Eigen::Vector2d& center :
           {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.07, -0.11)}) {
        worst = std::min(worst, OrbKeypoints(*g, center, 640, 360, m_per_px,
                                             kTagLimitedExposure));
      }
      std::printf("%s: ORB keypoints at %.0f mm/px (640x360): %d\n", name,
                  1000 * m_per_px, worst);
      EXPECT_GT(worst, m_per_px < 0.0075 ? 800 : 400) << name;
    }
  }
}

// The lawn's mid-scale structure stays periodic with the tile (SfM must
// alias) and is not periodic with half the tile; its contrast is about that
// of the marsh and random ground (+-50 % at 5 mm, +-37 % at 10 mm). Without
// it the lawn had +-18 % and +-10 %.
TEST_F(GroundTextureTest, LawnMidScaleStructureRepeatsWithTheTile) {
  const double p = lawn_->tile_period_m();
  for (const double step : {0.005, 0.010}) {
    const cv::Mat a = Patch(*lawn_, -1.3, 0.4, 64, step);
    const cv::Mat b = Patch(*lawn_, -1.3 + p, 0.4 - 2 * p, 64, step);
    const cv::Mat half = Patch(*lawn_, -1.3 + 0.5 * p, 0.4, 64, step);
    const double contrast = Contrast(a);
    std::printf(
        "lawn at %.0f mm: NCC one period apart %.3f, half a period %.3f, "
        "contrast +-%.0f %%\n",
        1000 * step, Ncc(a, b), Ncc(a, half), 100 * contrast);
    EXPECT_GT(Ncc(a, b), 0.9);
    EXPECT_LT(std::abs(Ncc(a, half)), 0.5);
    EXPECT_GT(contrast, 0.3);
    EXPECT_LT(contrast, 0.6);
  }
}

TEST_F(GroundTextureTest, NearAndFarBlendWithoutASeam) {
  for (const GroundTexture* g : {marsh_.get(), random_.get()}) {
    const double half = 0.5 * g->options().near_extent_m;
    const double inner = half - g->options().blend_band_m;
    for (double y : {-0.3, 0.2}) {
      for (double edge : {inner, half}) {
        const Eigen::Vector3f a = g->Albedo(edge - 1e-6, y, 0.004);
        const Eigen::Vector3f b = g->Albedo(edge + 1e-6, y, 0.004);
        EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-3) << edge;
      }
    }
    // Beyond the near square the far tile repeats (up to the modulation).
    const double p = g->far_period_m();
    const Eigen::Vector3f a = g->Albedo(5.0, 1.0, 0.004);
    const Eigen::Vector3f b = g->Albedo(5.0 + p, 1.0, 0.004);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 0.3f * a.maxCoeff() + 0.002f);
  }
  const double periods = marsh_->far_period_m() / marsh_->tile_period_m();
  EXPECT_NEAR(periods, std::round(periods), 1e-9);  // vegetation stays periodic
}

TEST_F(GroundTextureTest, AlbedoIsBoundedAndSafe) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const GroundTexture* g : {lawn_.get(), marsh_.get(), random_.get()}) {
    for (double x : {-1e7, -10.0, 0.0, 0.37, 1e9, nan}) {
      for (double f : {0.0, 1e-4, 0.01, 1.0, 1e6, nan}) {
        const Eigen::Vector3f a =
            g->Albedo(x, -x, f, Eigen::Vector2d(1, 1), 5 * f);
        EXPECT_TRUE(a.allFinite());
        EXPECT_GE(a.minCoeff(), 0.0f);
        EXPECT_LE(a.maxCoeff(), 1.0f);
      }
    }
  }
  EXPECT_LT(lawn_->MemoryBytes(), size_t{40} << 20);
  EXPECT_GT(marsh_->MemoryBytes(), size_t{2000} * 2000 * 4);
}

TEST_F(GroundTextureTest, PreviewPngAndProgress) {
  const std::string dir = CreateTestDir();
  const std::string path = dir + "/lawn.png";
  WriteGroundPreviewPng(path, *lawn_, {0.1, 0.2}, 320, 200, 0.001);
  const cv::Mat image = cv::imread(path);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 320);
  EXPECT_EQ(image.rows, 200);
  EXPECT_THROW(WriteGroundPreviewPng(dir + "/missing/x.png", *lawn_, {0, 0}, 8,
                                     8, 0.001),
               Error);
  std::vector<double> fractions;
  GroundTextureOptions o = SmallOptions(GroundScene::kRandom);
  o.near_extent_m = 0.5;
  o.blend_band_m = 0.1;
  GroundTexture::Create(o, [&](double f) { fractions.push_back(f); });
  ASSERT_FALSE(fractions.empty());
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
}

TEST_F(GroundTextureTest, AlbedoTiming) {
  // Prints ns per call; the bound only catches pathologies (shared CI).
  const int n = 1 << 19;
  for (const GroundTexture* g : {lawn_.get(), marsh_.get()}) {
    float sink = 0;
    Timer timer;
    for (int k = 0; k < n; ++k) {  // downward camera: isotropic, raster
      sink += g->Albedo(-0.5 + (k & 1023) * 0.0005, -0.3 + (k >> 10) * 0.0005,
                        0.0005)
                  .x();
    }
    const double iso = timer.ElapsedSeconds() * 1e9 / n;
    timer.Restart();
    for (int k = 0; k < n; ++k) {  // forward camera: grazing, 4 taps
      sink += g->Albedo(-0.9 + (k & 1023) * 0.002, 0.1 + (k >> 10) * 0.002,
                        0.002, Eigen::Vector2d(0.2, 1.0), 0.009)
                  .x();
    }
    const double aniso = timer.ElapsedSeconds() * 1e9 / n;
    std::printf(
        "%s Albedo: isotropic %.1f ns/call, anisotropic (ratio 4.5) %.1f "
        "ns/call%s\n",
        GroundSceneName(g->options().scene).c_str(), iso, aniso,
        sink > 0 ? "" : " ");
    EXPECT_LT(iso, 2000.0);
    EXPECT_LT(aniso, 5000.0);
  }
}

}  // namespace
}  // namespace dcslam
