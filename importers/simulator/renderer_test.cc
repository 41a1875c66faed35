#include "importers/simulator/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "colmap_ext/util/check.h"
#include "importers/simulator/survey.h"

namespace dcslam {
namespace {

// One tiny lawn site and rig, shared by the tests (building it takes ~1 s).
struct TinySite {
  SurveyOptions options;
  std::unique_ptr<Scene> scene;
  std::unique_ptr<SurveyPath> path;
  SurveyRig rig;
};

TinySite MakeSite() {
  TinySite s;
  s.options = ResolveSurveyOptions(SurveyOptions());
  s.scene = Scene::Create(s.options.scene, 5);
  s.path = std::make_unique<SurveyPath>(s.options.path, 5);
  s.rig = CreateSurveyRig(s.options.rig, 5);
  return s;
}

const TinySite& Site() {
  static const TinySite site = MakeSite();
  return site;
}

Rigid3d CamFromWorld(const TinySite& site, const Rigid3d& walker_from_cam,
                     double t_s) {
  return (site.path->WorldFromWalker(t_s) * walker_from_cam).Inverse();
}

TEST(CameraRays, RaysProjectToPixelCentres) {
  const Camera& camera = Site().rig.doc_camera;
  const CameraRays rays(camera);
  double max_error = 0.0;
  for (int r = 0; r < rays.height(); r += 37) {
    for (int c = 0; c < rays.width(); c += 41) {
      const Eigen::Vector3d d = rays.PixelRay(c, r);
      const Eigen::Vector2d uv = camera.ImgFromCam(d);
      max_error =
          std::max(max_error, (uv - Eigen::Vector2d(c + 0.5, r + 0.5)).norm());
      EXPECT_NEAR(d.norm(), 1.0, 1e-6);
    }
  }
  // Stored as floats: ~1e-7 rad, far below a pixel.
  EXPECT_LT(max_error, 2e-3);
  EXPECT_NEAR(rays.PixelAngle(rays.width() / 2, rays.height() / 2),
              1.0 / camera.FocalLengthX(), 1e-5);
}

TEST(Renderer, DepthPointsLieOnTheSurface) {
  const TinySite& site = Site();
  const CameraRays rays(site.rig.doc_camera);
  RenderOptions render = site.options.doc_render;
  render.write_depth = true;
  const Rigid3d cam_from_world =
      CamFromWorld(site, site.rig.WalkerFromCam2(), 6.0);
  const RenderedImage out =
      RenderImage(*site.scene, rays, {cam_from_world}, render, 1.0, 1);
  ASSERT_EQ(out.image.type(), CV_8UC3);
  const Rigid3d world_from_cam = cam_from_world.Inverse();
  int checked = 0;
  for (int r = 0; r < rays.height(); r += 23) {
    for (int c = 0; c < rays.width(); c += 29) {
      const float z = out.depth.at<float>(r, c);
      ASSERT_GT(z, 0.3f);  // Looking down: ground everywhere.
      const Eigen::Vector3d d = rays.PixelRay(c, r);
      const Eigen::Vector3d p = world_from_cam * (d * (z / d.z()));
      EXPECT_NEAR(p.z(), site.scene->terrain().Height(p.x(), p.y()), 2e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
  // Exposure is sensible: neither black nor saturated.
  const cv::Scalar mean = cv::mean(out.image);
  EXPECT_GT(mean[1], 40);
  EXPECT_LT(mean[1], 200);
}

TEST(Renderer, StereoDisparityMatchesRenderedDepth) {
  const TinySite& site = Site();
  const CameraRays rays(site.rig.loc_camera);
  RenderOptions render = site.options.loc_render;
  render.write_depth = true;
  const double t_s = 5.0;
  const RenderedImage left = RenderImage(
      *site.scene, rays, {CamFromWorld(site, site.rig.walker_from_cam0, t_s)},
      render, 1.0, 1);
  const RenderedImage right = RenderImage(
      *site.scene, rays, {CamFromWorld(site, site.rig.WalkerFromCam1(), t_s)},
      render, 1.0, 2);
  auto sgbm = cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25, 1, 0, 10, 0, 0,
                                     cv::StereoSGBM::MODE_HH);
  cv::Mat disparity16;
  sgbm->compute(left.image, right.image, disparity16);
  const double fb =
      site.rig.loc_camera.FocalLengthX() * site.rig.options.baseline_m;
  std::vector<double> errors;
  for (int r = 0; r < disparity16.rows; r += 2) {
    for (int c = 80; c < disparity16.cols; c += 2) {
      const short d16 = disparity16.at<short>(r, c);
      const float z = left.depth.at<float>(r, c);
      if (d16 <= 0 || z <= 0.0f || z > 8.0f) continue;
      errors.push_back(std::abs(d16 / 16.0 - fb / z));
    }
  }
  ASSERT_GT(errors.size(), 5000u);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p90 = errors[errors.size() * 9 / 10];
  std::cout << "disparity |error| median " << median << " px, p90 " << p90
            << " px over " << errors.size() << " pixels\n";
  EXPECT_LT(median, 0.3);
  EXPECT_LT(p90, 1.0);
}

TEST(Renderer, DeterministicAndSeedDependentNoise) {
  const TinySite& site = Site();
  const CameraRays rays(site.rig.loc_camera);
  const Rigid3d pose = CamFromWorld(site, site.rig.walker_from_cam0, 3.0);
  const auto a =
      RenderImage(*site.scene, rays, {pose}, site.options.loc_render, 1.0, 9);
  const auto b =
      RenderImage(*site.scene, rays, {pose}, site.options.loc_render, 1.0, 9);
  const auto c =
      RenderImage(*site.scene, rays, {pose}, site.options.loc_render, 1.0, 10);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.image, c.image, cv::NORM_INF), 0.0);
  // Noise only: the images agree on average.
  EXPECT_LT(cv::norm(a.image, c.image, cv::NORM_L1) / a.image.total(), 4.0);
}

TEST(Renderer, RejectsBadOptions) {
  RenderOptions o;
  o.supersampling = 0;
  EXPECT_THROW(o.Check(), Error);
  o = RenderOptions();
  o.motion_blur_samples = 100;
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace dcslam
