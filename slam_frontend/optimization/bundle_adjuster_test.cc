#include "slam_frontend/optimization/bundle_adjuster.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>

#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/optimization_test_util.h"

namespace dcslam {
namespace {

using testing_util::Perturb;
using testing_util::PositionError;
using testing_util::RotationErrorDeg;

struct TestBundle {
  testing_util::Scene truth;
  BundleProblem problem;  // perturbed, noisy
};

// Scene with noisy observations, poses (except the fixed ones) perturbed by
// 5 cm / 1 deg and points by ~10 cm.
TestBundle MakeBundle(const testing_util::SceneOptions& scene_options,
                      double noise_px, int num_fixed, uint64_t seed) {
  TestBundle b;
  b.truth = testing_util::MakeScene(scene_options);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  BundleProblem& p = b.problem;
  for (size_t i = 0; i < b.truth.cam_from_world.size(); ++i) {
    const bool fixed = static_cast<int>(i) < num_fixed;
    p.cam_from_world.push_back(
        fixed ? b.truth.cam_from_world[i]
              : Perturb(b.truth.cam_from_world[i], 0.05, 1.0, &rng));
    p.pose_fixed.push_back(fixed ? 1 : 0);
  }
  for (const Eigen::Vector3d& x : b.truth.points) {
    p.points.push_back(
        x + 0.06 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
  }
  p.observations = b.truth.observations;
  for (BundleProblem::Obs& o : p.observations) {
    testing_util::AddNoise(noise_px, &o.obs, &rng);
  }
  return b;
}

// Whitened reprojection RMS per coordinate (px at octave 0) over inliers.
double WhitenedRms(const StereoCamera& camera, const BundleProblem& p,
                   const std::vector<char>& is_outlier) {
  double sum = 0;
  int count = 0;
  for (size_t i = 0; i < p.observations.size(); ++i) {
    if (is_outlier[i]) continue;
    const BundleProblem::Obs& o = p.observations[i];
    sum += ObservationChi2(camera, o.obs,
                           p.cam_from_world[o.pose] * p.points[o.point]);
    count += o.obs.IsStereo() ? 3 : 2;
  }
  return std::sqrt(sum / count);
}

double MaxPoseError(const TestBundle& b, double* max_rotation_deg) {
  double max_position = 0;
  *max_rotation_deg = 0;
  for (size_t i = 0; i < b.truth.cam_from_world.size(); ++i) {
    max_position = std::max(
        max_position,
        PositionError(b.problem.cam_from_world[i], b.truth.cam_from_world[i]));
    *max_rotation_deg = std::max(*max_rotation_deg,
                                 RotationErrorDeg(b.problem.cam_from_world[i],
                                                  b.truth.cam_from_world[i]));
  }
  return max_position;
}

testing_util::SceneOptions SmallScene(uint64_t seed) {
  testing_util::SceneOptions options;
  options.num_poses = 5;
  options.num_points = 600;
  options.seed = seed;
  return options;
}

TEST(BundleAdjuster, ConvergesWithHalfPixelNoise) {
  TestBundle b = MakeBundle(SmallScene(1), 0.5, 1, 2);
  std::vector<char> is_outlier;
  const double rms_before =
      WhitenedRms(b.truth.camera, b.problem,
                  std::vector<char>(b.problem.observations.size(), 0));
  const BundleAdjusterResult result = AdjustBundle(
      b.truth.camera, BundleAdjusterOptions(), &b.problem, &is_outlier);
  ASSERT_EQ(is_outlier.size(), b.problem.observations.size());
  EXPECT_FALSE(result.cancelled);
  EXPECT_LT(result.final_cost, result.initial_cost);
  const double rms = WhitenedRms(b.truth.camera, b.problem, is_outlier);
  double rotation_deg;
  const double position = MaxPoseError(b, &rotation_deg);
  std::printf(
      "BA 5 poses: RMS %.3f -> %.3f px, %d/%zu outliers, pose error "
      "%.2f mm / %.4f deg, %.1f ms\n",
      rms_before, rms, result.num_outliers, b.problem.observations.size(),
      1e3 * position, rotation_deg, result.time_ms);
  EXPECT_GT(rms, 0.4);
  EXPECT_LT(rms, 0.55);
  // 0.5 px noise is far below the chi2 thresholds: few rejections.
  EXPECT_LT(result.num_outliers, 0.08 * b.problem.observations.size());
  EXPECT_LT(position, 0.01);
  EXPECT_LT(rotation_deg, 0.05);
}

TEST(BundleAdjuster, FlagsOutliersAndPointsBehind) {
  TestBundle b = MakeBundle(SmallScene(3), 0.5, 1, 4);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, testing_util::kWidth);
  std::vector<char> injected(b.problem.observations.size(), 0);
  for (size_t i = 7; i < injected.size(); i += 20) {  // 5% gross outliers
    Observation& obs = b.problem.observations[i].obs;
    obs.uv = Eigen::Vector2d(
        u(rng), u(rng) * testing_util::kHeight / testing_util::kWidth);
    obs.u_right = std::max(0.0, obs.uv.x() - 10);
    injected[i] = 1;
  }
  // A landmark behind pose 1, observed at a plausible pixel.
  const Eigen::Vector3d behind =
      b.truth.cam_from_world[1].Inverse() * Eigen::Vector3d(0.5, 0.2, -5.0);
  b.problem.points.push_back(behind);
  BundleProblem::Obs o;
  o.pose = 1;
  o.point = b.problem.points.size() - 1;
  o.obs.uv = Eigen::Vector2d(400, 250);
  b.problem.observations.push_back(o);
  injected.push_back(1);

  std::vector<char> is_outlier;
  AdjustBundle(b.truth.camera, BundleAdjusterOptions(), &b.problem,
               &is_outlier);
  for (size_t i = 0; i < injected.size(); ++i) {
    if (injected[i]) {
      EXPECT_TRUE(is_outlier[i]) << i;
    }
  }
  double rotation_deg;
  b.truth.points.push_back(behind);
  EXPECT_LT(MaxPoseError(b, &rotation_deg), 0.01);
  EXPECT_LT(rotation_deg, 0.05);
}

TEST(BundleAdjuster, MonocularWithTwoFixedPoses) {
  testing_util::SceneOptions options = SmallScene(6);
  options.stereo = false;
  TestBundle b = MakeBundle(options, 0.5, 2, 7);
  std::vector<char> is_outlier;
  AdjustBundle(b.truth.camera, BundleAdjusterOptions(), &b.problem,
               &is_outlier);
  double rotation_deg;
  const double position = MaxPoseError(b, &rotation_deg);
  EXPECT_LT(WhitenedRms(b.truth.camera, b.problem, is_outlier), 0.55);
  EXPECT_LT(position, 0.02);
  EXPECT_LT(rotation_deg, 0.05);
}

TEST(BundleAdjuster, RelativePoseHoldsUnobservedPose) {
  TestBundle b = MakeBundle(SmallScene(8), 0.5, 1, 9);
  // Pose 5: no observations, tied to (free) pose 3 by a relative pose only.
  const Rigid3d cam5_from_world = testing_util::CamFromWorldAt(3.0, 0.1);
  const Rigid3d cam5_from_cam3 =
      cam5_from_world * b.truth.cam_from_world[3].Inverse();
  std::mt19937_64 rng(10);
  b.problem.cam_from_world.push_back(Perturb(cam5_from_world, 0.3, 5.0, &rng));
  b.problem.pose_fixed.push_back(0);
  BundleProblem::RelativePose r;
  r.pose_a = 3;
  r.pose_b = 5;
  r.b_from_a = cam5_from_cam3;
  r.sqrt_information = 100.0 * Matrix6d::Identity();
  b.problem.relative_poses.push_back(r);
  std::vector<char> is_outlier;
  AdjustBundle(b.truth.camera, BundleAdjusterOptions(), &b.problem,
               &is_outlier);
  // The only constraint on pose 5 is satisfied exactly...
  const Rigid3d expected = cam5_from_cam3 * b.problem.cam_from_world[3];
  EXPECT_LT(PositionError(b.problem.cam_from_world[5], expected), 1e-6);
  EXPECT_LT(RotationErrorDeg(b.problem.cam_from_world[5], expected), 1e-5);
  // ...so pose 5 is as good as pose 3.
  EXPECT_LT(PositionError(b.problem.cam_from_world[5], cam5_from_world), 0.02);
  EXPECT_LT(RotationErrorDeg(b.problem.cam_from_world[5], cam5_from_world),
            0.05);
}

// Monocular BA with only pose 0 fixed: scale is a gauge freedom, so a map
// started at 0.8x scale stays there unless pose priors pin it.
TEST(BundleAdjuster, PosePriorsFixMonocularScale) {
  testing_util::SceneOptions options = SmallScene(31);
  options.stereo = false;
  const TestBundle start = [&] {
    TestBundle b = MakeBundle(options, 0.5, 1, 32);
    constexpr double kScale = 0.8;  // pose 0 sits at the world origin
    for (Rigid3d& pose : b.problem.cam_from_world) pose.translation *= kScale;
    for (Eigen::Vector3d& x : b.problem.points) x *= kScale;
    return b;
  }();
  // Relative error of the camera-centre distances from pose 0 (= the
  // translation norms, as pose 0 is at the origin).
  auto max_scale_error = [](const TestBundle& b) {
    double max_error = 0;
    for (size_t i = 1; i < b.truth.cam_from_world.size(); ++i) {
      const double truth = b.truth.cam_from_world[i].translation.norm();
      const double got = b.problem.cam_from_world[i].translation.norm();
      max_error = std::max(max_error, std::abs(got / truth - 1.0));
    }
    return max_error;
  };
  std::vector<char> is_outlier;
  TestBundle free_scale = start;
  AdjustBundle(free_scale.truth.camera, BundleAdjusterOptions(),
               &free_scale.problem, &is_outlier);

  TestBundle pinned = start;
  Matrix6d sqrt_info = Matrix6d::Identity();
  sqrt_info.diagonal() << Eigen::Vector3d::Constant(1.0 / 0.01),  // 0.6 deg
      Eigen::Vector3d::Constant(1.0 / 0.05);                      // 5 cm
  for (const uint32_t i : {2u, 4u}) {
    pinned.problem.pose_priors.push_back(
        {i, pinned.truth.cam_from_world[i], sqrt_info});
  }
  const BundleAdjusterResult result =
      AdjustBundle(pinned.truth.camera, BundleAdjusterOptions(),
                   &pinned.problem, &is_outlier);
  double rotation_deg;
  const double position = MaxPoseError(pinned, &rotation_deg);
  std::printf(
      "Mono scale: max |t| error %.2f%% free, %.3f%% with 2 priors; pose "
      "error %.2f mm / %.4f deg, %.1f ms\n",
      100 * max_scale_error(free_scale), 100 * max_scale_error(pinned),
      1e3 * position, rotation_deg, result.time_ms);
  EXPECT_GT(max_scale_error(free_scale), 0.05);  // the gauge really is free
  EXPECT_LT(max_scale_error(pinned), 0.01);
  EXPECT_LT(WhitenedRms(pinned.truth.camera, pinned.problem, is_outlier), 0.55);
  EXPECT_LT(position, 0.02);
  EXPECT_LT(rotation_deg, 0.05);
}

TEST(BundleAdjuster, PosePriorHoldsUnobservedPose) {
  TestBundle b = MakeBundle(SmallScene(33), 0.5, 1, 34);
  // Pose 5: no observations, only a prior. A prior on fixed pose 0 (far off)
  // is ignored.
  const Rigid3d prior = testing_util::CamFromWorldAt(2.5, -0.1);
  std::mt19937_64 rng(35);
  b.problem.cam_from_world.push_back(Perturb(prior, 0.3, 5.0, &rng));
  b.problem.pose_fixed.push_back(0);
  b.problem.pose_priors.push_back({5, prior, 10.0 * Matrix6d::Identity()});
  b.problem.pose_priors.push_back(
      {0, testing_util::CamFromWorldAt(9.0, 0.5), Matrix6d::Identity()});
  const Rigid3d pose0 = b.problem.cam_from_world[0];
  std::vector<char> is_outlier;
  AdjustBundle(b.truth.camera, BundleAdjusterOptions(), &b.problem,
               &is_outlier);
  EXPECT_LT(PositionError(b.problem.cam_from_world[5], prior), 1e-6);
  EXPECT_LT(RotationErrorDeg(b.problem.cam_from_world[5], prior), 1e-5);
  EXPECT_EQ(b.problem.cam_from_world[0].translation, pose0.translation);
  b.truth.cam_from_world.push_back(prior);
  double rotation_deg;
  EXPECT_LT(MaxPoseError(b, &rotation_deg), 0.01);

  // A problem of pose priors only is accepted.
  BundleProblem only_priors;
  only_priors.cam_from_world = {Perturb(prior, 0.2, 3.0, &rng)};
  only_priors.pose_fixed = {0};
  only_priors.pose_priors.push_back({0, prior, Matrix6d::Identity()});
  AdjustBundle(b.truth.camera, BundleAdjusterOptions(), &only_priors,
               &is_outlier);
  EXPECT_TRUE(is_outlier.empty());
  EXPECT_LT(PositionError(only_priors.cam_from_world[0], prior), 1e-6);
  EXPECT_LT(RotationErrorDeg(only_priors.cam_from_world[0], prior), 1e-5);
}

TEST(BundleAdjuster, FixedPointsAndPosesStayUnchanged) {
  TestBundle b = MakeBundle(SmallScene(11), 0.5, 1, 12);
  b.problem.point_fixed.assign(b.problem.points.size(), 0);
  for (size_t i = 0; i < b.problem.points.size(); i += 4) {
    b.problem.points[i] = b.truth.points[i];
    b.problem.point_fixed[i] = 1;
  }
  const BundleProblem before = b.problem;
  std::vector<char> is_outlier;
  AdjustBundle(b.truth.camera, BundleAdjusterOptions(), &b.problem,
               &is_outlier);
  for (size_t i = 0; i < b.problem.points.size(); i += 4) {
    EXPECT_EQ(b.problem.points[i], before.points[i]);
  }
  EXPECT_EQ(b.problem.cam_from_world[0].rotation.coeffs(),
            before.cam_from_world[0].rotation.coeffs());
  EXPECT_NE(b.problem.points[1], before.points[1]);
  double rotation_deg;
  EXPECT_LT(MaxPoseError(b, &rotation_deg), 0.01);
}

// Degenerate Schur structures: only points free, or only poses free.
TEST(BundleAdjuster, StructureOnlyAndMotionOnly) {
  TestBundle structure = MakeBundle(SmallScene(21), 0.0, 5, 22);
  std::vector<char> is_outlier;
  AdjustBundle(structure.truth.camera, BundleAdjusterOptions(),
               &structure.problem, &is_outlier);
  double max_point_error = 0;
  for (size_t i = 0; i < structure.truth.points.size(); ++i) {
    max_point_error = std::max(
        max_point_error,
        (structure.problem.points[i] - structure.truth.points[i]).norm());
  }
  EXPECT_LT(max_point_error, 1e-4);

  TestBundle motion = MakeBundle(SmallScene(23), 0.0, 0, 24);
  motion.problem.points = motion.truth.points;
  motion.problem.point_fixed.assign(motion.problem.points.size(), 1);
  AdjustBundle(motion.truth.camera, BundleAdjusterOptions(), &motion.problem,
               &is_outlier);
  double rotation_deg;
  EXPECT_LT(MaxPoseError(motion, &rotation_deg), 1e-4);
  EXPECT_LT(rotation_deg, 1e-3);
}

TEST(BundleAdjuster, SparseSchurMatchesDenseSchur) {
  TestBundle dense = MakeBundle(SmallScene(13), 0.5, 1, 14);
  TestBundle sparse = dense;
  BundleAdjusterOptions options;
  std::vector<char> outlier_dense, outlier_sparse;
  AdjustBundle(dense.truth.camera, options, &dense.problem, &outlier_dense);
  options.max_poses_dense_schur = 0;
  AdjustBundle(sparse.truth.camera, options, &sparse.problem, &outlier_sparse);
  EXPECT_EQ(outlier_dense, outlier_sparse);
  for (size_t i = 0; i < dense.problem.cam_from_world.size(); ++i) {
    EXPECT_LT(PositionError(dense.problem.cam_from_world[i],
                            sparse.problem.cam_from_world[i]),
              1e-6);
  }
}

TEST(BundleAdjuster, CancellationLeavesProblemUnchanged) {
  TestBundle b = MakeBundle(SmallScene(15), 0.5, 1, 16);
  const BundleProblem before = b.problem;
  std::atomic<bool> cancel(true);
  BundleAdjusterOptions options;
  options.cancel = &cancel;
  std::vector<char> is_outlier(3, 7);
  const BundleAdjusterResult result =
      AdjustBundle(b.truth.camera, options, &b.problem, &is_outlier);
  EXPECT_TRUE(result.cancelled);
  EXPECT_EQ(is_outlier, std::vector<char>(3, 7));
  for (size_t i = 0; i < before.cam_from_world.size(); ++i) {
    EXPECT_EQ(b.problem.cam_from_world[i].rotation.coeffs(),
              before.cam_from_world[i].rotation.coeffs());
    EXPECT_EQ(b.problem.cam_from_world[i].translation,
              before.cam_from_world[i].translation);
  }
  EXPECT_EQ(b.problem.points, before.points);

  cancel = false;  // Not cancelled: a normal run.
  const BundleAdjusterResult normal =
      AdjustBundle(b.truth.camera, options, &b.problem, &is_outlier);
  EXPECT_FALSE(normal.cancelled);
  EXPECT_NE(b.problem.points, before.points);
}

TEST(BundleAdjuster, BadInputThrows) {
  const TestBundle b = MakeBundle(SmallScene(17), 0.5, 1, 18);
  const StereoCamera& camera = b.truth.camera;
  std::vector<char> is_outlier;
  const BundleAdjusterOptions options;
  BundleProblem empty;
  EXPECT_THROW(AdjustBundle(camera, options, &empty, &is_outlier), Error);
  BundleProblem p = b.problem;
  p.observations[3].point = p.points.size();
  EXPECT_THROW(AdjustBundle(camera, options, &p, &is_outlier), Error);
  p = b.problem;
  p.observations[3].pose = 99;
  EXPECT_THROW(AdjustBundle(camera, options, &p, &is_outlier), Error);
  p = b.problem;
  p.pose_fixed.pop_back();
  EXPECT_THROW(AdjustBundle(camera, options, &p, &is_outlier), Error);
  p = b.problem;
  p.point_fixed.assign(2, 0);
  EXPECT_THROW(AdjustBundle(camera, options, &p, &is_outlier), Error);
  p = b.problem;
  p.relative_poses.push_back({1, 1, Rigid3d(), Matrix6d::Identity()});
  EXPECT_THROW(AdjustBundle(camera, options, &p, &is_outlier), Error);
  p = b.problem;
  p.relative_poses.push_back({1, 9, Rigid3d(), Matrix6d::Identity()});
  EXPECT_THROW(AdjustBundle(camera, options, &p, &is_outlier), Error);
  p = b.problem;
  p.pose_priors.push_back({9, Rigid3d(), Matrix6d::Identity()});
  EXPECT_THROW(AdjustBundle(camera, options, &p, &is_outlier), Error);
  p = b.problem;
  Matrix6d nan_info = Matrix6d::Identity();
  nan_info(2, 2) = std::nan("");
  p.pose_priors.push_back({1, Rigid3d(), nan_info});
  EXPECT_THROW(AdjustBundle(camera, options, &p, &is_outlier), Error);
  p = b.problem;
  StereoCamera mono = camera;
  mono.baseline_m = 0;
  EXPECT_THROW(AdjustBundle(mono, options, &p, &is_outlier), Error);
  BundleAdjusterOptions bad = options;
  bad.initial_iterations = 0;
  EXPECT_THROW(AdjustBundle(camera, bad, &p, &is_outlier), Error);
}

// ORB-SLAM-sized local BA: 10 keyframes, 2000 points, ~8000 observations,
// 2 fixed keyframes.
TEST(BundleAdjuster, LocalBundleTiming) {
  testing_util::SceneOptions options;
  options.num_poses = 10;
  options.num_points = 2000;
  options.max_views_per_point = 4;
  options.seed = 19;
  TestBundle b = MakeBundle(options, 0.5, 2, 20);
  std::vector<char> is_outlier;
  const BundleAdjusterResult result = AdjustBundle(
      b.truth.camera, BundleAdjusterOptions(), &b.problem, &is_outlier);
  double rotation_deg;
  const double position = MaxPoseError(b, &rotation_deg);
  const double rms = WhitenedRms(b.truth.camera, b.problem, is_outlier);
  std::printf(
      "Local BA 10 KF / %zu points / %zu obs: %.1f ms, RMS %.3f px, "
      "%d outliers, pose error %.2f mm / %.4f deg\n",
      b.problem.points.size(), b.problem.observations.size(), result.time_ms,
      rms, result.num_outliers, 1e3 * position, rotation_deg);
  EXPECT_GT(b.problem.observations.size(), 7000u);
  EXPECT_LT(rms, 0.55);
  EXPECT_LT(position, 0.01);
  EXPECT_LT(result.time_ms, 5000.0);  // Loose: gross regressions only.
}

// Global BA: more poses than max_poses_dense_schur, so SPARSE_SCHUR.
TEST(BundleAdjuster, GlobalBundleTiming) {
  testing_util::SceneOptions options;
  options.num_poses = 60;
  options.num_points = 4000;
  options.step_m = 0.5;
  options.max_views_per_point = 5;
  options.seed = 25;
  TestBundle b = MakeBundle(options, 0.5, 1, 26);
  std::vector<char> is_outlier;
  const BundleAdjusterResult result = AdjustBundle(
      b.truth.camera, BundleAdjusterOptions(), &b.problem, &is_outlier);
  double rotation_deg;
  const double position = MaxPoseError(b, &rotation_deg);
  const double rms = WhitenedRms(b.truth.camera, b.problem, is_outlier);
  std::printf(
      "Global BA 60 KF / %zu points / %zu obs: %.1f ms, RMS %.3f px, "
      "pose error %.2f mm / %.4f deg\n",
      b.problem.points.size(), b.problem.observations.size(), result.time_ms,
      rms, 1e3 * position, rotation_deg);
  EXPECT_LT(rms, 0.55);
  EXPECT_LT(position, 0.05);
  EXPECT_LT(rotation_deg, 0.2);
}

}  // namespace
}  // namespace dcslam
