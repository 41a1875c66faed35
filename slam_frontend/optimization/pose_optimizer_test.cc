#include "slam_frontend/optimization/pose_optimizer.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/optimization/optimization_test_util.h"

namespace dcslam {
namespace {

using testing_util::Perturb;
using testing_util::PositionError;
using testing_util::RotationErrorDeg;

struct Frame {
  StereoCamera camera;
  Rigid3d cam_from_world;  // ground truth
  std::vector<Eigen::Vector3d> points;
  std::vector<Observation> observations;
};

// The first max_obs observations of pose 2 in a synthetic scene.
Frame MakeFrame(bool stereo, size_t max_obs, uint64_t seed) {
  testing_util::SceneOptions options;
  options.num_poses = 5;
  options.num_points = 1500;
  options.stereo = stereo;
  options.seed = seed;
  const testing_util::Scene scene = testing_util::MakeScene(options);
  Frame frame;
  frame.camera = scene.camera;
  frame.cam_from_world = scene.cam_from_world[2];
  for (const BundleProblem::Obs& o : scene.observations) {
    if (o.pose != 2 || frame.observations.size() >= max_obs) continue;
    frame.points.push_back(scene.points[o.point]);
    frame.observations.push_back(o.obs);
  }
  return frame;
}

void AddNoise(double sigma_px, uint64_t seed, Frame* frame) {
  std::mt19937_64 rng(seed);
  for (Observation& obs : frame->observations) {
    testing_util::AddNoise(sigma_px, &obs, &rng);
  }
}

// Replaces every fifth observation by a random pixel; returns their flags.
std::vector<char> InjectOutliers(uint64_t seed, Frame* frame) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, testing_util::kWidth);
  std::uniform_real_distribution<double> v(0, testing_util::kHeight);
  std::vector<char> injected(frame->observations.size(), 0);
  for (size_t i = 0; i < injected.size(); i += 5) {
    Observation& obs = frame->observations[i];
    obs.uv = Eigen::Vector2d(u(rng), v(rng));
    if (obs.IsStereo())
      obs.u_right = std::max(0.0, obs.uv.x() - 20 * v(rng) / 480);
    injected[i] = 1;
  }
  return injected;
}

TEST(PoseOptimizer, RecoversPerturbedPoseNoiseFree) {
  const Frame frame = MakeFrame(true, 300, 1);
  ASSERT_EQ(frame.observations.size(), 300u);
  std::mt19937_64 rng(7);
  Rigid3d pose = Perturb(frame.cam_from_world, 0.05, 2.0, &rng);
  std::vector<char> is_outlier;
  const PoseOptimizerResult result =
      OptimizePose(frame.camera, frame.points, frame.observations,
                   PoseOptimizerOptions(), &pose, &is_outlier);
  EXPECT_EQ(result.num_inliers, 300);
  EXPECT_TRUE(result.converged);
  EXPECT_LT(result.final_cost, 1e-12);
  EXPECT_LT(PositionError(pose, frame.cam_from_world), 1e-3);
  EXPECT_LT(RotationErrorDeg(pose, frame.cam_from_world), 0.01);
}

TEST(PoseOptimizer, BoundedErrorWithOnePixelNoise) {
  Frame frame = MakeFrame(true, 300, 2);
  AddNoise(1.0, 3, &frame);
  std::mt19937_64 rng(8);
  Rigid3d pose = Perturb(frame.cam_from_world, 0.05, 2.0, &rng);
  std::vector<char> is_outlier;
  const PoseOptimizerResult result =
      OptimizePose(frame.camera, frame.points, frame.observations,
                   PoseOptimizerOptions(), &pose, &is_outlier);
  std::printf("1 px noise: %d inliers, error %.2f mm / %.4f deg\n",
              result.num_inliers,
              1e3 * PositionError(pose, frame.cam_from_world),
              RotationErrorDeg(pose, frame.cam_from_world));
  // chi2 thresholds are 95% quantiles: ~5% of the inliers get rejected.
  EXPECT_GT(result.num_inliers, 0.88 * 300);
  EXPECT_LT(PositionError(pose, frame.cam_from_world), 0.02);
  EXPECT_LT(RotationErrorDeg(pose, frame.cam_from_world), 0.1);
}

TEST(PoseOptimizer, FlagsGrossOutliers) {
  Frame frame = MakeFrame(true, 300, 3);
  const std::vector<char> injected = InjectOutliers(4, &frame);
  std::mt19937_64 rng(9);
  Rigid3d pose = Perturb(frame.cam_from_world, 0.05, 2.0, &rng);
  std::vector<char> is_outlier;
  const PoseOptimizerResult result =
      OptimizePose(frame.camera, frame.points, frame.observations,
                   PoseOptimizerOptions(), &pose, &is_outlier);
  EXPECT_EQ(is_outlier, injected);
  EXPECT_EQ(result.num_inliers, 240);
  EXPECT_LT(PositionError(pose, frame.cam_from_world), 1e-3);
  EXPECT_LT(RotationErrorDeg(pose, frame.cam_from_world), 0.01);
}

TEST(PoseOptimizer, FlagsGrossOutliersWithNoise) {
  Frame frame = MakeFrame(true, 300, 5);
  AddNoise(1.0, 6, &frame);
  const std::vector<char> injected = InjectOutliers(7, &frame);
  std::mt19937_64 rng(10);
  Rigid3d pose = Perturb(frame.cam_from_world, 0.05, 2.0, &rng);
  std::vector<char> is_outlier;
  OptimizePose(frame.camera, frame.points, frame.observations,
               PoseOptimizerOptions(), &pose, &is_outlier);
  for (size_t i = 0; i < injected.size(); ++i) {
    if (injected[i]) {
      EXPECT_TRUE(is_outlier[i]) << i;
    }
  }
  EXPECT_LT(PositionError(pose, frame.cam_from_world), 0.02);
  EXPECT_LT(RotationErrorDeg(pose, frame.cam_from_world), 0.1);
}

TEST(PoseOptimizer, MonocularOnly) {
  Frame frame = MakeFrame(false, 300, 11);
  for (const Observation& obs : frame.observations) {
    ASSERT_FALSE(obs.IsStereo());
  }
  std::mt19937_64 rng(12);
  Rigid3d pose = Perturb(frame.cam_from_world, 0.05, 2.0, &rng);
  std::vector<char> is_outlier;
  PoseOptimizerResult result =
      OptimizePose(frame.camera, frame.points, frame.observations,
                   PoseOptimizerOptions(), &pose, &is_outlier);
  EXPECT_EQ(result.num_inliers, 300);
  EXPECT_LT(PositionError(pose, frame.cam_from_world), 1e-3);
  EXPECT_LT(RotationErrorDeg(pose, frame.cam_from_world), 0.01);

  AddNoise(1.0, 13, &frame);
  pose = Perturb(frame.cam_from_world, 0.05, 2.0, &rng);
  is_outlier.clear();
  result = OptimizePose(frame.camera, frame.points, frame.observations,
                        PoseOptimizerOptions(), &pose, &is_outlier);
  EXPECT_GT(result.num_inliers, 0.88 * 300);
  EXPECT_LT(PositionError(pose, frame.cam_from_world), 0.05);
  EXPECT_LT(RotationErrorDeg(pose, frame.cam_from_world), 0.15);
}

TEST(PoseOptimizer, PointsBehindCameraAreOutliers) {
  Frame frame = MakeFrame(true, 200, 14);
  // Mirror 20 landmarks behind the camera but keep their (valid-looking)
  // pixels: in front they would be inliers, behind they must be rejected.
  const Rigid3d world_from_cam = frame.cam_from_world.Inverse();
  for (size_t i = 0; i < 20; ++i) {
    const Eigen::Vector3d p = frame.cam_from_world * frame.points[i];
    frame.points.push_back(world_from_cam *
                           Eigen::Vector3d(-p.x(), -p.y(), -p.z()));
    frame.observations.push_back(frame.observations[i]);
  }
  std::mt19937_64 rng(15);
  Rigid3d pose = Perturb(frame.cam_from_world, 0.02, 0.5, &rng);
  std::vector<char> is_outlier;
  const PoseOptimizerResult result =
      OptimizePose(frame.camera, frame.points, frame.observations,
                   PoseOptimizerOptions(), &pose, &is_outlier);
  EXPECT_EQ(result.num_inliers, 200);
  for (size_t i = 200; i < 220; ++i) EXPECT_TRUE(is_outlier[i]) << i;
  EXPECT_LT(PositionError(pose, frame.cam_from_world), 1e-3);
}

TEST(PoseOptimizer, ReclassifiesInitiallyRejected) {
  const Frame frame = MakeFrame(true, 200, 16);
  std::vector<char> is_outlier(200, 0);
  for (size_t i = 0; i < 200; i += 3) is_outlier[i] = 1;
  std::mt19937_64 rng(17);
  Rigid3d pose = Perturb(frame.cam_from_world, 0.02, 0.5, &rng);
  const PoseOptimizerResult result =
      OptimizePose(frame.camera, frame.points, frame.observations,
                   PoseOptimizerOptions(), &pose, &is_outlier);
  EXPECT_EQ(result.num_inliers, 200);
  EXPECT_EQ(std::count(is_outlier.begin(), is_outlier.end(), 1), 0);
}

TEST(PoseOptimizer, TooFewObservationsLeavePoseUnchanged) {
  const Frame frame = MakeFrame(true, 5, 18);
  const Rigid3d initial = frame.cam_from_world;
  Rigid3d pose = initial;
  std::vector<char> is_outlier;
  const PoseOptimizerResult result =
      OptimizePose(frame.camera, frame.points, frame.observations,
                   PoseOptimizerOptions(), &pose, &is_outlier);
  EXPECT_FALSE(result.converged);
  EXPECT_EQ(pose.translation, initial.translation);
  is_outlier.clear();
  const PoseOptimizerResult empty = OptimizePose(
      frame.camera, {}, {}, PoseOptimizerOptions(), &pose, &is_outlier);
  EXPECT_EQ(empty.num_inliers, 0);
}

TEST(PoseOptimizer, BadInputThrows) {
  const Frame frame = MakeFrame(true, 50, 19);
  Rigid3d pose = frame.cam_from_world;
  std::vector<char> is_outlier;
  std::vector<Eigen::Vector3d> fewer_points(frame.points.begin(),
                                            frame.points.end() - 1);
  EXPECT_THROW(OptimizePose(frame.camera, fewer_points, frame.observations,
                            PoseOptimizerOptions(), &pose, &is_outlier),
               Error);
  std::vector<char> wrong_size(3, 0);
  EXPECT_THROW(OptimizePose(frame.camera, frame.points, frame.observations,
                            PoseOptimizerOptions(), &pose, &wrong_size),
               Error);
  StereoCamera mono = frame.camera;
  mono.baseline_m = 0;  // but the observations are stereo
  EXPECT_THROW(OptimizePose(mono, frame.points, frame.observations,
                            PoseOptimizerOptions(), &pose, &is_outlier),
               Error);
  StereoCamera bad = frame.camera;
  bad.fx = 0;
  EXPECT_THROW(OptimizePose(bad, frame.points, frame.observations,
                            PoseOptimizerOptions(), &pose, &is_outlier),
               Error);
  PoseOptimizerOptions bad_options;
  bad_options.num_rounds = 0;
  EXPECT_THROW(OptimizePose(frame.camera, frame.points, frame.observations,
                            bad_options, &pose, &is_outlier),
               Error);
  std::vector<Observation> bad_obs = frame.observations;
  bad_obs[0].inv_sigma2 = -1;
  EXPECT_THROW(OptimizePose(frame.camera, frame.points, bad_obs,
                            PoseOptimizerOptions(), &pose, &is_outlier),
               Error);
}

// Every-frame tracking cost: 300 stereo observations, 1 px noise, 20%
// outliers, 4 rounds of 10 iterations.
TEST(PoseOptimizer, Timing) {
  Frame frame = MakeFrame(true, 300, 20);
  AddNoise(1.0, 21, &frame);
  InjectOutliers(22, &frame);
  std::mt19937_64 rng(23);
  const Rigid3d initial = Perturb(frame.cam_from_world, 0.03, 1.0, &rng);
  constexpr int kRuns = 300;
  double total_ms = 0, max_ms = 0;
  for (int run = 0; run < kRuns; ++run) {
    Rigid3d pose = initial;
    std::vector<char> is_outlier;
    const Timer timer;
    OptimizePose(frame.camera, frame.points, frame.observations,
                 PoseOptimizerOptions(), &pose, &is_outlier);
    const double ms = timer.ElapsedMs();
    total_ms += ms;
    max_ms = std::max(max_ms, ms);
  }
  std::printf(
      "OptimizePose (300 stereo obs, 20%% outliers): mean %.3f ms, "
      "max %.3f ms\n",
      total_ms / kRuns, max_ms);
  // Loose bound: only catches gross regressions on a loaded machine.
  EXPECT_LT(total_ms / kRuns, 20.0);
}

}  // namespace
}  // namespace dcslam
