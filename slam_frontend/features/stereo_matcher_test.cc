#include "slam_frontend/features/stereo_matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "importers/simulator/renderer.h"
#include "importers/simulator/survey.h"
#include "slam_frontend/features/features_test_util.h"

namespace dcslam {
namespace {

struct ErrorStats {
  size_t count = 0;
  double median = 0.0, within_1px = 0.0;
};

ErrorStats Stats(std::vector<double> errors) {
  ErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  s.median = errors[errors.size() / 2];
  s.within_1px =
      static_cast<double>(std::upper_bound(errors.begin(), errors.end(), 1.0) -
                          errors.begin()) /
      errors.size();
  return s;
}

TEST(StereoMatcherOptions, Check) {
  StereoMatcherOptions o;
  EXPECT_NO_THROW(o.Check());
  o.sad_window_half_size = 0;
  EXPECT_THROW(o.Check(), Error);
  o = StereoMatcherOptions();
  o.min_depth_m = 5.0;
  o.max_depth_m = 2.0;
  EXPECT_THROW(o.Check(), Error);
}

TEST(MatchStereo, ConstantSubPixelDisparity) {
  const cv::Mat left = MakeTexturedImage(640, 360, 21);
  // Right image R(u) = L(u + d) + offset: disparity d everywhere.
  const double d = 7.3;
  cv::Mat right;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, d, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size(),
                 cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
  right += cv::Scalar(8);
  const OrbExtractor extractor{OrbExtractorOptions()};
  const OrbFeatures fl = extractor.Extract(left);
  const OrbFeatures fr = extractor.Extract(right);
  const double fx = 400, baseline = 0.1;
  const StereoMatches m =
      MatchStereo(fl, fr, fx, baseline, StereoMatcherOptions());
  ASSERT_EQ(m.u_right.size(), fl.keypoints.size());
  std::vector<double> errors;
  int counted = 0;
  for (size_t i = 0; i < fl.keypoints.size(); ++i) {
    if (m.u_right[i] < 0) {
      EXPECT_EQ(m.depth[i], -1.f);
      EXPECT_EQ(m.right_index[i], -1);
      continue;
    }
    ++counted;
    const double disparity = fl.keypoints[i].pt.x() - m.u_right[i];
    EXPECT_NEAR(m.depth[i], fx * baseline / disparity, 1e-3 * m.depth[i]);
    errors.push_back(std::abs(disparity - d));
  }
  EXPECT_EQ(counted, m.num_matches);
  const ErrorStats s = Stats(errors);
  std::cout << "constant disparity: " << s.count << "/" << fl.keypoints.size()
            << " matched, median |error| " << s.median << " px, within 1 px "
            << s.within_1px << "\n";
  // Unmatched: mostly no right keypoint detected at the spot.
  EXPECT_GT(s.count, 0.55 * fl.keypoints.size());
  EXPECT_LT(s.median, 0.1);
  EXPECT_GT(s.within_1px, 0.97);
}

TEST(MatchStereo, DepthBoundsNarrowTheSearch) {
  const cv::Mat left = MakeTexturedImage(640, 360, 22);
  cv::Mat right;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 10.0, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size(),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
  const OrbExtractor extractor{OrbExtractorOptions()};
  const OrbFeatures fl = extractor.Extract(left), fr = extractor.Extract(right);
  // fx * b = 40: disparity 10 px is at 4 m.
  StereoMatcherOptions o;
  const int unbounded = MatchStereo(fl, fr, 400, 0.1, o).num_matches;
  o.min_depth_m = 3.0;
  o.max_depth_m = 6.0;
  const int around_truth = MatchStereo(fl, fr, 400, 0.1, o).num_matches;
  EXPECT_GT(unbounded, 500);
  EXPECT_GT(around_truth, 0.95 * unbounded);
  // Bounds that exclude the truth leave only (few) wrong matches, and
  // every depth respects them.
  for (const auto& [lo, hi] : {std::pair{5.0, 0.0}, std::pair{0.0, 3.0}}) {
    o.min_depth_m = lo;
    o.max_depth_m = hi;
    const StereoMatches m = MatchStereo(fl, fr, 400, 0.1, o);
    EXPECT_LT(m.num_matches, 0.3 * unbounded) << lo << " - " << hi << " m";
    for (const float z : m.depth) {
      if (z < 0) continue;
      EXPECT_GE(z, lo);
      if (hi > 0) {
        EXPECT_LE(z, hi);
      }
    }
  }
}

TEST(MatchStereo, RejectsInconsistentInput) {
  const cv::Mat image = MakeTexturedImage(320, 240, 23);
  const OrbExtractor extractor{OrbExtractorOptions()};
  const OrbFeatures f = extractor.Extract(image);
  const StereoMatcherOptions o;
  EXPECT_THROW(MatchStereo(f, f, 0.0, 0.1, o), Error);
  EXPECT_THROW(MatchStereo(f, f, 400, -0.1, o), Error);
  OrbFeatures broken = f;
  broken.descriptors.pop_back();
  EXPECT_THROW(MatchStereo(f, broken, 400, 0.1, o), Error);
  broken = f;
  broken.keypoints[0].octave = 20;
  EXPECT_THROW(MatchStereo(broken, f, 400, 0.1, o), Error);
  const OrbFeatures other = extractor.Extract(MakeTexturedImage(330, 240, 23));
  EXPECT_THROW(MatchStereo(f, other, 400, 0.1, o), Error);
  OrbExtractorOptions coarse;
  coarse.scale_factor = 1.5;
  EXPECT_THROW(MatchStereo(f, OrbExtractor(coarse).Extract(image), 400, 0.1, o),
               Error);
  // Nothing to match is fine.
  EXPECT_EQ(
      MatchStereo(OrbFeatures{{}, {}, f.pyramid}, f, 400, 0.1, o).num_matches,
      0);
}

// Disparity fx * b / z of the rendered depth, bilinear at COLMAP point p;
// < 0 if any neighbour is sky.
double TrueDisparity(const cv::Mat& depth, const Eigen::Vector2f& p,
                     double fb) {
  const double x = p.x() - 0.5, y = p.y() - 0.5;
  const int x0 = static_cast<int>(std::floor(x)),
            y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= depth.cols || y0 + 1 >= depth.rows) {
    return -1;
  }
  const double ax = x - x0, ay = y - y0;
  double sum = 0.0;
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const float z = depth.at<float>(y0 + dy, x0 + dx);
      if (z <= 0.f) return -1;
      sum += (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay) * fb / z;
    }
  }
  return sum;
}

TEST(MatchStereo, RenderedPairWithKnownDepth) {
  const SurveyOptions options = ResolveSurveyOptions(SurveyOptions());
  const std::unique_ptr<Scene> scene = Scene::Create(options.scene, 5);
  const SurveyPath path(options.path, 5);
  const SurveyRig rig = CreateSurveyRig(options.rig, 5);
  const CameraRays rays(rig.loc_camera);
  RenderOptions render = options.loc_render;
  render.write_depth = true;
  const double t_s = 5.0;
  const Rigid3d world_from_walker = path.WorldFromWalker(t_s);
  const RenderedImage left = RenderImage(
      *scene, rays, {(world_from_walker * rig.walker_from_cam0).Inverse()},
      render, 1.0, 1);
  const RenderedImage right = RenderImage(
      *scene, rays, {(world_from_walker * rig.WalkerFromCam1()).Inverse()},
      render, 1.0, 2);
  ASSERT_EQ(left.image.type(), CV_8UC1);

  const OrbExtractor extractor{OrbExtractorOptions()};
  const OrbFeatures fl = extractor.Extract(left.image);
  const OrbFeatures fr = extractor.Extract(right.image);
  const double fx = rig.loc_camera.FocalLengthX();
  const double baseline = rig.options.baseline_m;
  Timer timer;
  const StereoMatches m =
      MatchStereo(fl, fr, fx, baseline, StereoMatcherOptions());
  const double match_ms = timer.ElapsedMs();

  std::vector<double> errors;
  std::vector<std::vector<double>> per_octave(8);
  int with_depth = 0;  // Keypoints on the ground or objects (not sky).
  for (size_t i = 0; i < fl.keypoints.size(); ++i) {
    const OrbKeypoint& kp = fl.keypoints[i];
    const double truth = TrueDisparity(left.depth, kp.pt, fx * baseline);
    if (truth < 0) continue;
    ++with_depth;
    if (m.u_right[i] < 0) continue;
    const double e = std::abs(kp.pt.x() - m.u_right[i] - truth);
    errors.push_back(e);
    per_octave[kp.octave].push_back(e);
  }
  const ErrorStats s = Stats(errors);
  std::cout << "rendered pair: " << fl.keypoints.size() << " keypoints ("
            << with_depth << " with depth), " << m.num_matches
            << " matches; |disparity error| median " << s.median
            << " px, within 1 px " << s.within_1px << "; MatchStereo "
            << match_ms << " ms\n";
  for (int l = 0; l < 8; ++l) {
    const ErrorStats so = Stats(per_octave[l]);
    std::cout << "  octave " << l << ": " << so.count << " matches, median "
              << so.median << " px, within 1 px " << so.within_1px << "\n";
  }
  // ORB-SLAM matches keypoint to keypoint: about half the left keypoints
  // have no right keypoint detected at their match (quadtree selection).
  EXPECT_GT(s.count, 0.45 * with_depth);
  EXPECT_LT(s.median, 0.3);
  EXPECT_GT(s.within_1px, 0.9);
}

}  // namespace
}  // namespace dcslam
