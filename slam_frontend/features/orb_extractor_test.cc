#include "slam_frontend/features/orb_extractor.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/features/features_test_util.h"
#include "slam_frontend/features/keypoint_grid.h"

namespace dcslam {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Signed difference a - b of two angles, in (-180, 180].
double AngleDiffDeg(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

std::vector<Eigen::Vector2f> Points(const OrbFeatures& f) {
  std::vector<Eigen::Vector2f> pts;
  for (const OrbKeypoint& kp : f.keypoints) pts.push_back(kp.pt);
  return pts;
}

std::vector<int> Octaves(const OrbFeatures& f) {
  std::vector<int> octaves;
  for (const OrbKeypoint& kp : f.keypoints) octaves.push_back(kp.octave);
  return octaves;
}

// Matches of `a`'s keypoints in `b` after mapping a's positions by `map`:
// the nearest keypoint of b at octave a.octave + octave_shift within one
// level pixel.
struct Correspondences {
  int num_tested = 0;
  std::vector<double> descriptor_distance, angle_error_deg;
};
template <typename Map>
Correspondences FindCorrespondences(const OrbFeatures& a, const OrbFeatures& b,
                                    const cv::Size& b_size, Map map,
                                    int octave_shift, int max_octave_a,
                                    double angle_offset_deg) {
  const KeypointGrid grid(Points(b), Octaves(b), b_size.width, b_size.height);
  Correspondences out;
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    const OrbKeypoint& ka = a.keypoints[i];
    if (ka.octave > max_octave_a) continue;
    ++out.num_tested;
    const int octave_b = ka.octave + octave_shift;
    const Eigen::Vector2f p = map(ka.pt);
    const float radius = static_cast<float>(b.pyramid.scales[octave_b]);
    int best = -1;
    float best_d = 1e9f;
    for (const uint32_t j :
         grid.FeaturesInArea(p.x(), p.y(), radius, octave_b, octave_b)) {
      const float d = (b.keypoints[j].pt - p).norm();
      if (d < best_d) best_d = d, best = static_cast<int>(j);
    }
    if (best < 0) continue;
    out.descriptor_distance.push_back(
        HammingDistance(a.descriptors[i], b.descriptors[best]));
    out.angle_error_deg.push_back(std::abs(AngleDiffDeg(
        b.keypoints[best].angle_deg, ka.angle_deg + angle_offset_deg)));
  }
  return out;
}

TEST(OrbExtractorOptions, Check) {
  OrbExtractorOptions o;
  EXPECT_NO_THROW(o.Check());
  o.scale_factor = 1.0;
  EXPECT_THROW(o.Check(), Error);
  o = OrbExtractorOptions();
  o.min_fast_threshold = 30;
  EXPECT_THROW(o.Check(), Error);
  o = OrbExtractorOptions();
  o.edge_threshold_px = 10;
  EXPECT_THROW(o.Check(), Error);
  o = OrbExtractorOptions();
  o.max_num_features = 0;
  EXPECT_THROW(OrbExtractor{o}, Error);
}

TEST(OrbExtractor, RejectsBadImages) {
  const OrbExtractor extractor{OrbExtractorOptions()};
  EXPECT_THROW(extractor.Extract(cv::Mat()), Error);
  EXPECT_THROW(extractor.Extract(cv::Mat(100, 100, CV_8UC3)), Error);
  EXPECT_THROW(extractor.Extract(cv::Mat(100, 100, CV_16UC1)), Error);
  EXPECT_THROW(extractor.Extract(cv::Mat(100, 100, CV_32FC1)), Error);
  // Too small for the border: no features, no crash.
  const OrbFeatures tiny = extractor.Extract(cv::Mat(30, 30, CV_8UC1, 128));
  EXPECT_TRUE(tiny.keypoints.empty());
  const OrbFeatures one = extractor.Extract(cv::Mat(1, 1, CV_8UC1, 128));
  EXPECT_TRUE(one.keypoints.empty());
}

TEST(OrbExtractor, LevelBudgetsAndScales) {
  OrbExtractorOptions o;
  const std::vector<int> n = FeaturesPerLevel(o);
  ASSERT_EQ(n.size(), 8u);
  EXPECT_EQ(std::accumulate(n.begin(), n.end(), 0), 1000);
  EXPECT_EQ(n[0], 217);  // 1000 * (1 - 1/1.2) / (1 - 1.2^-8), rounded.
  for (int l = 1; l + 1 < 8; ++l) EXPECT_NEAR(n[l], n[l - 1] / 1.2, 1.0);
  const OrbExtractor extractor(o);
  for (int l = 0; l < 8; ++l) {
    EXPECT_NEAR(extractor.scales()[l], std::pow(1.2, l), 1e-12);
    EXPECT_NEAR(extractor.inv_sigma2()[l], std::pow(1.2, -2 * l), 1e-12);
  }
}

TEST(OrbExtractor, PyramidIsAnOwnedCopyWithExactScales) {
  cv::Mat image = MakeTexturedImage(640, 360, 1);
  const ImagePyramid pyramid = BuildImagePyramid(image, 1.2, 8);
  ASSERT_EQ(pyramid.levels.size(), 8u);
  image.setTo(0);
  EXPECT_GT(cv::mean(pyramid.levels[0])[0], 50.0);
  for (int l = 0; l < 8; ++l) {
    EXPECT_EQ(pyramid.levels[l].type(), CV_8UC1);
    EXPECT_NEAR(pyramid.scales[l], std::pow(1.2, l), 1e-12);
    EXPECT_NEAR(pyramid.levels[l].cols, 640 / pyramid.scales[l], 2.0);
  }
}

TEST(OrbExtractor, Deterministic) {
  const cv::Mat image = MakeTexturedImage(640, 360, 2);
  const OrbExtractor extractor{OrbExtractorOptions()};
  const OrbFeatures a = extractor.Extract(image);
  const OrbFeatures b = extractor.Extract(image);
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  ASSERT_GT(a.keypoints.size(), 0u);
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    EXPECT_EQ(a.keypoints[i].pt, b.keypoints[i].pt);
    EXPECT_EQ(a.keypoints[i].angle_deg, b.keypoints[i].angle_deg);
    EXPECT_EQ(a.keypoints[i].octave, b.keypoints[i].octave);
    EXPECT_EQ(a.descriptors[i], b.descriptors[i]);
  }
}

// Count near the budget, every part of the image covered, sane attributes.
void CheckCountAndSpread(int width, int height, int budget) {
  const cv::Mat image = MakeTexturedImage(width, height, 3);
  OrbExtractorOptions o;
  o.max_num_features = budget;
  const OrbExtractor extractor(o);
  const OrbFeatures f = extractor.Extract(image);
  ASSERT_EQ(f.keypoints.size(), f.descriptors.size());
  EXPECT_GE(f.keypoints.size(), 0.95 * budget);
  EXPECT_LE(f.keypoints.size(), static_cast<size_t>(budget));
  // All octaves on a 16 x 9 grid (the outer ring of cells is partly in the
  // border margin), and octave 0 alone on a coarser grid of its area.
  constexpr int kCols = 16, kRows = 9, kCols0 = 8, kRows0 = 4;
  std::vector<int> cells(kCols * kRows, 0), cells0(kCols0 * kRows0, 0);
  int previous_octave = 0;
  for (const OrbKeypoint& kp : f.keypoints) {
    EXPECT_GE(kp.octave, previous_octave);  // Grouped by octave.
    previous_octave = kp.octave;
    const double s = extractor.scales()[kp.octave];
    // Inside the level's detection area, in level pixel indices.
    const cv::Mat& level = f.pyramid.levels[kp.octave];
    const Eigen::Vector2f p = ImageToLevelPixel(kp.pt, s);
    EXPECT_GE(p.x(), o.edge_threshold_px - 1e-3);
    EXPECT_LT(p.x(), level.cols - o.edge_threshold_px);
    EXPECT_GE(p.y(), o.edge_threshold_px - 1e-3);
    EXPECT_LT(p.y(), level.rows - o.edge_threshold_px);
    const double margin = o.edge_threshold_px * s;
    EXPECT_GE(kp.angle_deg, 0.f);
    EXPECT_LT(kp.angle_deg, 360.f);
    EXPECT_FLOAT_EQ(kp.size, 31 * s);
    EXPECT_GE(kp.response, o.min_fast_threshold);
    ++cells[std::min(kRows - 1, static_cast<int>(kp.pt.y() * kRows / height)) *
                kCols +
            std::min(kCols - 1, static_cast<int>(kp.pt.x() * kCols / width))];
    if (kp.octave == 0) {
      const double u = (kp.pt.x() - margin) / (width - 2 * margin);
      const double v = (kp.pt.y() - margin) / (height - 2 * margin);
      ++cells0[std::min(kRows0 - 1, static_cast<int>(v * kRows0)) * kCols0 +
               std::min(kCols0 - 1, static_cast<int>(u * kCols0))];
    }
  }
  int covered_inner = 0;
  for (int r = 1; r + 1 < kRows; ++r) {
    for (int c = 1; c + 1 < kCols; ++c)
      covered_inner += cells[r * kCols + c] > 0;
  }
  const int num_inner = (kRows - 2) * (kCols - 2);
  const auto [min0, max0] = std::minmax_element(cells0.begin(), cells0.end());
  const double mean0 =
      std::accumulate(cells0.begin(), cells0.end(), 0.0) / cells0.size();
  std::cout << width << "x" << height << ": " << f.keypoints.size()
            << " keypoints, inner cells covered " << covered_inner << "/"
            << num_inner << "; octave 0 per cell min " << *min0 << " max "
            << *max0 << " mean " << mean0 << "\n";
  EXPECT_EQ(covered_inner, num_inner);
  EXPECT_GE(*min0, 0.3 * mean0);
  EXPECT_LE(*max0, 2.0 * mean0);
}

TEST(OrbExtractor, CountNearBudgetAndEvenSpread) {
  CheckCountAndSpread(640, 360, 1000);
  CheckCountAndSpread(1280, 720, 2000);
}

TEST(OrbExtractor, LowContrastCellsFallBackToTheMinimumThreshold) {
  // Left half textured, right half at 1/8 contrast: the initial threshold
  // finds (almost) nothing on the right, the retry does.
  cv::Mat image = MakeTexturedImage(640, 360, 4);
  cv::Mat right = image(cv::Rect(320, 0, 320, 360));
  right.convertTo(right, CV_8UC1, 0.125, 112);
  OrbExtractorOptions o;
  int right_with_retry = 0, right_without = 0;
  for (const int min_threshold : {7, 20}) {
    o.min_fast_threshold = min_threshold;
    const OrbFeatures f = OrbExtractor(o).Extract(image);
    int n = 0;
    for (const OrbKeypoint& kp : f.keypoints) n += kp.pt.x() > 330;
    (min_threshold == 7 ? right_with_retry : right_without) = n;
  }
  std::cout << "keypoints in the low-contrast half: " << right_with_retry
            << " with retry, " << right_without << " without\n";
  EXPECT_GT(right_with_retry, 100);
  EXPECT_LT(right_without, 0.2 * right_with_retry);
}

TEST(OrbExtractor, RotationInvariance) {
  const cv::Mat image = MakeTexturedImage(640, 360, 5);
  cv::Mat rotated;
  cv::rotate(image, rotated, cv::ROTATE_90_CLOCKWISE);
  const OrbExtractor extractor{OrbExtractorOptions()};
  const OrbFeatures a = extractor.Extract(image);
  const OrbFeatures b = extractor.Extract(rotated);
  // Pixel (x, y) -> (rows - 1 - y, x), i.e. COLMAP (u, v) -> (rows - v, u).
  const float rows = static_cast<float>(image.rows);
  const Correspondences c = FindCorrespondences(
      a, b, rotated.size(),
      [rows](const Eigen::Vector2f& p) {
        return Eigen::Vector2f(rows - p.y(), p.x());
      },
      0, 7, 90.0);
  const double redetected =
      static_cast<double>(c.descriptor_distance.size()) / c.num_tested;
  const double good_descriptors =
      std::count_if(c.descriptor_distance.begin(), c.descriptor_distance.end(),
                    [](double d) { return d < 40; }) /
      static_cast<double>(c.descriptor_distance.size());
  std::cout << "rotation 90: re-detected " << redetected << ", median dist "
            << Median(c.descriptor_distance) << " bits, < 40 bits "
            << good_descriptors << ", median angle error "
            << Median(c.angle_error_deg) << " deg\n";
  EXPECT_GT(redetected, 0.6);
  EXPECT_GT(good_descriptors, 0.85);
  EXPECT_LT(Median(c.descriptor_distance), 20);
  EXPECT_LT(Median(c.angle_error_deg), 3.0);
}

TEST(OrbExtractor, ArbitraryRotationSteersTheDescriptor) {
  // 30 degrees about the centre (interpolated, unlike the 90-degree case).
  const cv::Mat image = MakeTexturedImage(640, 480, 9);
  const cv::Point2f center(320, 240);
  const cv::Mat m = cv::getRotationMatrix2D(center, 30.0, 1.0);
  cv::Mat rotated;
  cv::warpAffine(image, rotated, m, image.size(), cv::INTER_CUBIC,
                 cv::BORDER_REFLECT);
  const OrbExtractor extractor{OrbExtractorOptions()};
  const OrbFeatures a = extractor.Extract(image);
  const OrbFeatures b = extractor.Extract(rotated);
  // warpAffine maps pixel indices; counter-clockwise on screen, so angles
  // (x towards y, y down) drop by 30 degrees. Skip corners rotated out.
  Eigen::Matrix<double, 2, 3> affine;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) affine(r, c) = m.at<double>(r, c);
  }
  auto map = [&affine](const Eigen::Vector2f& p) {
    const Eigen::Vector2d idx = p.cast<double>() - Eigen::Vector2d(0.5, 0.5);
    const Eigen::Vector2d q = affine * idx.homogeneous();
    return Eigen::Vector2f((q + Eigen::Vector2d(0.5, 0.5)).cast<float>());
  };
  OrbFeatures inside = a;
  inside.keypoints.clear();
  inside.descriptors.clear();
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    const Eigen::Vector2f q = map(a.keypoints[i].pt);
    const float margin = 25.f * extractor.scales()[a.keypoints[i].octave];
    if (q.x() < margin || q.y() < margin || q.x() > 640 - margin ||
        q.y() > 480 - margin) {
      continue;
    }
    inside.keypoints.push_back(a.keypoints[i]);
    inside.descriptors.push_back(a.descriptors[i]);
  }
  const Correspondences c =
      FindCorrespondences(inside, b, rotated.size(), map, 0, 7, -30.0);
  const double redetected =
      static_cast<double>(c.descriptor_distance.size()) / c.num_tested;
  std::cout << "rotation 30: re-detected " << redetected << ", median dist "
            << Median(c.descriptor_distance) << " bits, median angle error "
            << Median(c.angle_error_deg) << " deg\n";
  EXPECT_GT(redetected, 0.3);
  EXPECT_LT(Median(c.descriptor_distance), 40);
  EXPECT_LT(Median(c.angle_error_deg), 5.0);
}

TEST(OrbExtractor, ScaleConsistencyAcrossLevels) {
  // Zooming by scale_factor^2 moves every feature up two octaves, to the
  // zoomed position, with (about) the same descriptor.
  const cv::Mat small = MakeTexturedImage(640, 360, 6);
  const double zoom = 1.2 * 1.2;
  cv::Mat big;
  cv::resize(small, big, cv::Size(), zoom, zoom, cv::INTER_LINEAR);
  OrbExtractorOptions o;
  o.num_levels = 6;
  const OrbFeatures a = OrbExtractor(o).Extract(small);
  o.num_levels = 8;
  // Same per-level budget for levels 2.. of `big` as for 0.. of `small`.
  o.max_num_features = static_cast<int>(1000 * zoom * (1 - std::pow(1.2, -8)) /
                                        (1 - std::pow(1.2, -6)));
  const OrbFeatures b = OrbExtractor(o).Extract(big);
  const Correspondences c = FindCorrespondences(
      a, b, big.size(),
      [zoom](const Eigen::Vector2f& p) {
        return Eigen::Vector2f(p * static_cast<float>(zoom));
      },
      2, 5, 0.0);
  const double redetected =
      static_cast<double>(c.descriptor_distance.size()) / c.num_tested;
  std::cout << "zoom 1.44: re-detected two octaves up " << redetected
            << ", median dist " << Median(c.descriptor_distance)
            << " bits, median angle error " << Median(c.angle_error_deg)
            << " deg\n";
  EXPECT_GT(redetected, 0.5);
  EXPECT_LT(Median(c.descriptor_distance), 40);
  EXPECT_LT(Median(c.angle_error_deg), 5.0);
}

TEST(OrbExtractor, DescriptorsAreDistinctive) {
  const OrbFeatures f = OrbExtractor{OrbExtractorOptions()}.Extract(
      MakeTexturedImage(640, 360, 7));
  std::vector<double> d;
  const size_t n = f.descriptors.size();
  ASSERT_GT(n, 500u);
  for (size_t i = 0; i + 1 < n; i += 2) {
    d.push_back(HammingDistance(f.descriptors[i], f.descriptors[n - 1 - i]));
  }
  std::cout << "median distance between different features " << Median(d)
            << " bits\n";
  EXPECT_GT(Median(d), 90);
}

TEST(OrbExtractor, TimingPrinted) {
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);  // The budget is one core.
  for (const auto& [w, h, n] :
       {std::tuple{640, 360, 1000}, std::tuple{1280, 720, 2000}}) {
    const cv::Mat image = MakeTexturedImage(w, h, 8);
    OrbExtractorOptions o;
    o.max_num_features = n;
    const OrbExtractor extractor(o);
    extractor.Extract(image);  // Warm-up.
    constexpr int kRuns = 10;
    Timer timer;
    size_t count = 0;
    for (int i = 0; i < kRuns; ++i)
      count += extractor.Extract(image).keypoints.size();
    std::cout << "Extract " << w << "x" << h << ", " << count / kRuns
              << " features: " << timer.ElapsedMs() / kRuns << " ms\n";
  }
  cv::setNumThreads(threads);
}

}  // namespace
}  // namespace dcslam
