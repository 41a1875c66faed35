#include "slam_frontend/solvers/two_view.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstdio>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/solvers/two_view_models.h"
#include "slam_frontend/solvers/two_view_test_scene.h"

namespace dcslam {
namespace {

using two_view_test::Accuracy;
using two_view_test::Evaluate;
using two_view_test::MakeScene;
using two_view_test::Scene;
using two_view_test::SceneOptions;
using Model = TwoViewResult::Model;

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

TwoViewResult Initialize(const Scene& scene, uint64_t seed = 0) {
  TwoViewOptions options;
  options.random_seed = seed;
  return InitializeTwoView(scene.camera, scene.points1, scene.points2, options);
}

void Print(const char* name, const TwoViewResult& r, const Accuracy& a) {
  std::printf(
      "%s: RH %.3f, %d triangulated, parallax %.2f deg, rot %.2e deg, "
      "t %.2e deg, point error median %.2e max %.2e\n",
      name, r.score_h / (r.score_h + r.score_f), r.num_triangulated,
      r.parallax_deg, a.rotation_deg, a.translation_deg, a.median_point_error,
      a.max_point_error);
}

// At most max_fraction of the planted outliers are model inliers or
// triangulated (for F, an outlier within 2 px of its epipolar lines is
// consistent), and most true matches are inliers.
void ExpectOutliersFlagged(const Scene& scene, const TwoViewResult& r,
                           double max_fraction) {
  int outliers = 0, outliers_in = 0, outliers_tri = 0, good = 0, good_in = 0;
  for (size_t i = 0; i < scene.is_outlier.size(); ++i) {
    if (scene.is_outlier[i]) {
      ++outliers;
      outliers_in += r.inliers[i];
      outliers_tri += r.triangulated[i];
    } else {
      ++good;
      good_in += r.inliers[i];
    }
  }
  std::printf(
      "  outliers: %d/%d inliers, %d triangulated; true matches kept "
      "%d/%d\n",
      outliers_in, outliers, outliers_tri, good_in, good);
  EXPECT_LE(outliers_in, max_fraction * outliers);
  EXPECT_LE(outliers_tri, max_fraction * outliers);
  EXPECT_GE(good_in, 0.85 * good);
}

TEST(InitializeTwoView, PlanarSceneChoosesHomography) {
  const Scene scene = MakeScene(SceneOptions());
  const TwoViewResult r = Initialize(scene);
  ASSERT_TRUE(r.success) << r.failure;
  EXPECT_EQ(r.model, Model::kHomography);
  EXPECT_TRUE(r.failure.empty());
  const Accuracy a = Evaluate(scene, r);
  Print("planar exact", r, a);
  EXPECT_LT(a.rotation_deg, 0.1);
  EXPECT_LT(a.translation_deg, 1.0);
  EXPECT_LT(a.max_point_error, 0.01);
  EXPECT_GE(r.num_triangulated, 990);
  EXPECT_NEAR(r.cam2_from_cam1.translation.norm(), 1.0, 1e-12);
  // E matches the returned motion and the pixel H the truth's transfer.
  EXPECT_LT((r.E - EssentialFromPose(r.cam2_from_cam1)).norm(), 1e-12);
  const Eigen::Vector3d x = r.H * scene.points1[7].homogeneous();
  EXPECT_LT((x.head<2>() / x.z() - scene.points2[7]).norm(), 1e-6);
}

TEST(InitializeTwoView, PlanarSceneWithNoiseAndOutliers) {
  for (const uint64_t seed : {11, 12, 13, 14, 15}) {
    SceneOptions options;
    options.noise_px = 1.0;
    options.outlier_fraction = 0.2;
    options.seed = seed;
    const Scene scene = MakeScene(options);
    const TwoViewResult r = Initialize(scene, seed);
    ASSERT_TRUE(r.success) << r.failure;
    EXPECT_EQ(r.model, Model::kHomography);
    const Accuracy a = Evaluate(scene, r);
    Print("planar 1px 20%", r, a);
    EXPECT_LT(a.rotation_deg, 0.1);
    EXPECT_LT(a.translation_deg, 1.0);
    EXPECT_LT(a.median_point_error, 0.01);
    ExpectOutliersFlagged(scene, r, 0.01);
  }
}

TEST(InitializeTwoView, DescentOverGroundChoosesHomography) {
  // Translation along the ground normal: two equal singular values of H.
  for (const double noise : {0.0, 1.0}) {
    SceneOptions options;
    options.motion_m = Eigen::Vector3d(0, 0, -0.3);
    options.noise_px = noise;
    const Scene scene = MakeScene(options);
    const TwoViewResult r = Initialize(scene);
    ASSERT_TRUE(r.success) << noise << ": " << r.failure;
    EXPECT_EQ(r.model, Model::kHomography);
    const Accuracy a = Evaluate(scene, r);
    Print(noise > 0 ? "descent 1px" : "descent exact", r, a);
    // Motion along the optical axis is weak geometry (parallax vanishes at
    // the focus of expansion): with noise the bounds are 5x looser.
    const double factor = noise > 0 ? 5 : 1;
    EXPECT_LT(a.rotation_deg, 0.1 * factor);
    EXPECT_LT(a.translation_deg, 1.0 * factor);
    EXPECT_LT(a.median_point_error, 0.01 * factor);
  }
}

TEST(InitializeTwoView, ReliefSceneChoosesFundamental) {
  SceneOptions options;
  options.relief_m = 0.8;
  const Scene scene = MakeScene(options);
  const TwoViewResult r = Initialize(scene);
  ASSERT_TRUE(r.success) << r.failure;
  EXPECT_EQ(r.model, Model::kFundamental);
  const Accuracy a = Evaluate(scene, r);
  Print("relief exact", r, a);
  EXPECT_LT(a.rotation_deg, 0.1);
  EXPECT_LT(a.translation_deg, 1.0);
  EXPECT_LT(a.max_point_error, 0.01);
  EXPECT_GE(r.num_triangulated, 990);
}

TEST(InitializeTwoView, ReliefSceneWithNoiseAndOutliers) {
  for (const uint64_t seed : {21, 22, 23, 24, 25}) {
    SceneOptions options;
    options.relief_m = 0.5 + 0.1 * (seed - 21);
    options.noise_px = 1.0;
    options.outlier_fraction = 0.2;
    options.seed = seed;
    const Scene scene = MakeScene(options);
    const TwoViewResult r = Initialize(scene, seed);
    ASSERT_TRUE(r.success) << r.failure;
    EXPECT_EQ(r.model, Model::kFundamental);
    const Accuracy a = Evaluate(scene, r);
    Print("relief 1px 20%", r, a);
    EXPECT_LT(a.rotation_deg, 0.1);
    EXPECT_LT(a.translation_deg, 1.0);
    EXPECT_LT(a.median_point_error, 0.01);
    ExpectOutliersFlagged(scene, r, 0.03);
  }
}

TEST(InitializeTwoView, MildReliefIsWeakerGeometry) {
  // 0.1 m of relief at 1.5 m (a lawn): H does not fit, the 8-point F is
  // nearly degenerate and the calibrated local optimization carries the
  // pose (100 seeds: worst 0.5 deg / 2.4 deg; 4 deg / 22 deg without it).
  for (const uint64_t seed : {31, 32, 33, 34, 35}) {
    SceneOptions options;
    options.relief_m = 0.1;
    options.noise_px = 1.0;
    options.outlier_fraction = 0.2;
    options.seed = seed;
    const Scene scene = MakeScene(options);
    const TwoViewResult r = Initialize(scene, seed);
    ASSERT_TRUE(r.success) << r.failure;
    EXPECT_EQ(r.model, Model::kFundamental);
    const Accuracy a = Evaluate(scene, r);
    Print("relief 0.1 m 1px 20%", r, a);
    EXPECT_LT(a.rotation_deg, 1.0);
    EXPECT_LT(a.translation_deg, 5.0);
    EXPECT_LT(a.median_point_error, 0.02);
  }
}

TEST(InitializeTwoView, PureRotationFailsWithLowParallax) {
  for (const double noise : {0.0, 0.5, 1.0}) {
    for (const double relief : {0.0, 0.8}) {
      SceneOptions options;
      options.motion_m.setZero();
      options.rotation_deg = Eigen::Vector3d(2.0, -3.0, 5.0);
      options.noise_px = noise;
      options.relief_m = relief;
      const TwoViewResult r = Initialize(MakeScene(options));
      EXPECT_FALSE(r.success);
      EXPECT_TRUE(StartsWith(r.failure, "low parallax"))
          << "noise " << noise << " relief " << relief << ": " << r.failure;
      EXPECT_EQ(r.num_triangulated, 0);
    }
  }
}

TEST(InitializeTwoView, TinyBaselineFailsWithLowParallax) {
  for (const double baseline : {0.002, 0.01}) {
    SceneOptions options;
    options.motion_m = Eigen::Vector3d(baseline, 0, 0);
    options.noise_px = 0.5;
    const TwoViewResult r = Initialize(MakeScene(options));
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(StartsWith(r.failure, "low parallax"))
        << baseline << ": " << r.failure;
  }
}

TEST(InitializeTwoView, TooFewMatchesFailCleanly) {
  const Scene scene = MakeScene(SceneOptions());
  for (const size_t n : {0, 7, 49}) {
    const std::vector<Eigen::Vector2d> p1(scene.points1.begin(),
                                          scene.points1.begin() + n);
    const std::vector<Eigen::Vector2d> p2(scene.points2.begin(),
                                          scene.points2.begin() + n);
    const TwoViewResult r =
        InitializeTwoView(scene.camera, p1, p2, TwoViewOptions());
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(StartsWith(r.failure, "too few matches")) << r.failure;
    EXPECT_EQ(r.inliers.size(), n);
    EXPECT_EQ(r.model, Model::kNone);
  }
  // Only outliers: no model explains enough matches.
  SceneOptions options;
  options.outlier_fraction = 1.0;
  const TwoViewResult r = Initialize(MakeScene(options));
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(StartsWith(r.failure, "too few")) << r.failure;
}

TEST(InitializeTwoView, SameSeedSameResult) {
  SceneOptions options;
  options.noise_px = 1.0;
  options.outlier_fraction = 0.2;
  options.relief_m = 0.6;
  const Scene scene = MakeScene(options);
  const TwoViewResult a = Initialize(scene, 42);
  const TwoViewResult b = Initialize(scene, 42);
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.score_h, b.score_h);
  EXPECT_EQ(a.score_f, b.score_f);
  EXPECT_EQ(a.H, b.H);
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.cam2_from_cam1.rotation.coeffs(),
            b.cam2_from_cam1.rotation.coeffs());
  EXPECT_EQ(a.cam2_from_cam1.translation, b.cam2_from_cam1.translation);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.triangulated, b.triangulated);
  EXPECT_EQ(a.points, b.points);
  // Another seed samples other sets but agrees.
  const TwoViewResult c = Initialize(scene, 43);
  ASSERT_TRUE(c.success);
  EXPECT_LT(RotationAngleDeg(a.cam2_from_cam1.rotation *
                             c.cam2_from_cam1.rotation.inverse()),
            0.05);
}

TEST(InitializeTwoView, ThousandMatchesTakeAFewMilliseconds) {
  SceneOptions planar;
  planar.noise_px = 1.0;
  planar.outlier_fraction = 0.2;
  SceneOptions relief = planar;
  relief.relief_m = 0.8;
  for (const SceneOptions& options : {planar, relief}) {
    const Scene scene = MakeScene(options);
    Initialize(scene);  // warm-up
    constexpr int kRuns = 10;
    Timer timer;
    for (int i = 0; i < kRuns; ++i) ASSERT_TRUE(Initialize(scene, i).success);
    const double ms = timer.ElapsedMs() / kRuns;
    std::printf("InitializeTwoView, 1000 matches, relief %.1f m: %.2f ms\n",
                options.relief_m, ms);
    EXPECT_LT(ms, 50.0);  // a few ms in Release; slack for shared machines
  }
}

TEST(InitializeTwoView, BadInputThrows) {
  const Scene scene = MakeScene(SceneOptions());
  std::vector<Eigen::Vector2d> shorter = scene.points2;
  shorter.pop_back();
  EXPECT_THROW(
      InitializeTwoView(scene.camera, scene.points1, shorter, TwoViewOptions()),
      Error);
  std::vector<Eigen::Vector2d> nan = scene.points2;
  nan[3].x() = std::nan("");
  EXPECT_THROW(
      InitializeTwoView(scene.camera, scene.points1, nan, TwoViewOptions()),
      Error);
  TwoViewCamera bad = scene.camera;
  bad.fx = 0;
  EXPECT_THROW(
      InitializeTwoView(bad, scene.points1, scene.points2, TwoViewOptions()),
      Error);
  TwoViewOptions options;
  options.sigma_px = 0;
  EXPECT_THROW(options.Check(), Error);
  options = TwoViewOptions();
  options.max_iterations = 0;
  EXPECT_THROW(options.Check(), Error);
  options = TwoViewOptions();
  options.min_triangulated_fraction = 1.5;
  EXPECT_THROW(options.Check(), Error);
  options = TwoViewOptions();
  options.homography_ratio_threshold = 1.0;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_NO_THROW(TwoViewOptions().Check());
}

// A motion prior (e.g. from the localization trajectory) settles the
// homography's twofold ambiguity on flat ground and rejects motions that
// contradict it.
TEST(InitializeTwoView, MotionPriorResolvesPlanarAmbiguity) {
  int ambiguous_without = 0, succeeded_with = 0, trials = 0;
  for (const uint64_t seed : {21, 22, 23, 24, 25, 26, 27, 28}) {
    SceneOptions scene_options;
    scene_options.motion_m = Eigen::Vector3d(0.06, 0.02, 0.0);
    scene_options.rotation_deg = Eigen::Vector3d(0.3, -0.2, 0.5);
    scene_options.noise_px = 1.5;
    scene_options.seed = seed;
    const Scene scene = MakeScene(scene_options);
    TwoViewOptions options;
    options.random_seed = seed;
    options.min_parallax_deg = 0.5;
    const TwoViewResult plain =
        InitializeTwoView(scene.camera, scene.points1, scene.points2, options);
    ambiguous_without += plain.failure.rfind("ambiguous", 0) == 0;
    // The prior is 2 deg and 10 deg off the truth.
    Rigid3d prior = scene.cam2_from_cam1;
    prior.rotation =
        Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()) *
        prior.rotation;
    prior.translation =
        Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
        prior.translation;
    options.motion_prior = prior;
    const TwoViewResult guided =
        InitializeTwoView(scene.camera, scene.points1, scene.points2, options);
    ++trials;
    if (!guided.success) continue;
    ++succeeded_with;
    const Accuracy a = Evaluate(scene, guided);
    EXPECT_LT(a.rotation_deg, 0.5) << seed;
    EXPECT_LT(a.translation_deg, 5.0) << seed;
  }
  std::printf("ambiguous without prior %d/%d, success with prior %d/%d\n",
              ambiguous_without, trials, succeeded_with, trials);
  EXPECT_GE(succeeded_with, trials - 1);
  EXPECT_GE(succeeded_with, trials - ambiguous_without);
}

TEST(InitializeTwoView, MotionPriorRejectsContradictingMotion) {
  const Scene scene = MakeScene(SceneOptions());
  TwoViewOptions options;
  Rigid3d prior = scene.cam2_from_cam1;  // Turned 30 deg away.
  prior.rotation =
      Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
      prior.rotation;
  options.motion_prior = prior;
  const TwoViewResult r =
      InitializeTwoView(scene.camera, scene.points1, scene.points2, options);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.failure.rfind("disagrees with the prior", 0), 0u) << r.failure;
  options.motion_prior->translation.setZero();
  EXPECT_THROW(
      InitializeTwoView(scene.camera, scene.points1, scene.points2, options),
      Error);
}

}  // namespace
}  // namespace dcslam
