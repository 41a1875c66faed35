// Ceres hot paths on synthetic stereo scenes (the optimizer tests' ground
// scene, slam_frontend/optimization/optimization_test_util.h): one local
// bundle adjustment of keyframe-window size per iteration count, and the
// tracker's pose-only optimization on a frame's worth of matches.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <exception>
#include <random>
#include <string>
#include <vector>

#include "benchmarks/micro/micro_inputs.h"
#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/bundle_adjuster.h"
#include "slam_frontend/optimization/optimization_test_util.h"
#include "slam_frontend/optimization/pose_optimizer.h"

namespace dcslam {
namespace {

constexpr int kBundlePoses = 30;
constexpr int kBundlePoints = 2000;
constexpr int kBundleFixedPoses = 2;
constexpr int kPoseMatches = 300;

struct NoisyBundle {
  StereoCamera camera;
  BundleProblem problem;
  int num_residuals = 0;  // 2 per monocular, 3 per stereo observation.
};

// The scene with 0.5 px observation noise, free poses perturbed by 5 cm /
// 1 deg and points by ~6 cm, as in bundle_adjuster_test; each point keeps
// at most 8 views, like a landmark in ORB-SLAM's local window.
NoisyBundle MakeNoisyBundle(uint64_t seed) {
  testing_util::SceneOptions scene_options;
  scene_options.num_poses = kBundlePoses;
  scene_options.num_points = kBundlePoints;
  scene_options.max_views_per_point = 8;
  scene_options.seed = seed;
  const testing_util::Scene scene = testing_util::MakeScene(scene_options);
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> normal(0.0, 1.0);
  NoisyBundle b;
  b.camera = scene.camera;
  BundleProblem& p = b.problem;
  for (size_t i = 0; i < scene.cam_from_world.size(); ++i) {
    const bool fixed = static_cast<int>(i) < kBundleFixedPoses;
    p.cam_from_world.push_back(
        fixed
            ? scene.cam_from_world[i]
            : testing_util::Perturb(scene.cam_from_world[i], 0.05, 1.0, &rng));
    p.pose_fixed.push_back(fixed ? 1 : 0);
  }
  for (const Eigen::Vector3d& x : scene.points) {
    p.points.push_back(
        x + 0.06 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
  }
  p.observations = scene.observations;
  for (BundleProblem::Obs& o : p.observations) {
    testing_util::AddNoise(0.5, &o.obs, &rng);
    b.num_residuals += o.obs.IsStereo() ? 3 : 2;
  }
  return b;
}

void BM_LocalBundleAdjustment(benchmark::State& state) {
  try {
    const NoisyBundle bundle = MakeNoisyBundle(11);
    BundleAdjusterOptions options;
    options.initial_iterations = static_cast<int>(state.range(0));
    options.refine_iterations = 0;
    BundleAdjusterResult result;
    for (auto _ : state) {
      state.PauseTiming();
      BundleProblem problem = bundle.problem;
      std::vector<char> is_outlier;
      state.ResumeTiming();
      result = AdjustBundle(bundle.camera, options, &problem, &is_outlier);
      benchmark::DoNotOptimize(problem.points.data());
    }
    // The perturbed start is far from the optimum: any iteration lowers it.
    if (!(result.final_cost < 0.9 * result.initial_cost)) {
      state.SkipWithError(("bundle adjustment cost " +
                           std::to_string(result.initial_cost) + " -> " +
                           std::to_string(result.final_cost) +
                           ": the solver did not make progress")
                              .c_str());
      return;
    }
    state.counters["observations"] =
        static_cast<double>(bundle.problem.observations.size());
    state.counters["residuals"] = bundle.num_residuals;
    state.counters["residuals/s"] = benchmark::Counter(
        static_cast<double>(bundle.num_residuals) * state.range(0),
        benchmark::Counter::kIsIterationInvariantRate);
    state.counters["cost_ratio"] = result.final_cost / result.initial_cost;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

struct PoseStep {
  StereoCamera camera;
  Rigid3d truth;
  Rigid3d start;  // Perturbed like a motion-model prediction.
  std::vector<Eigen::Vector3d> points;
  std::vector<Observation> observations;
};

// kPoseMatches matches of pose 2 with 1 px noise and 10% gross outliers.
PoseStep MakePoseStep(uint64_t seed) {
  testing_util::SceneOptions scene_options;
  scene_options.num_poses = 5;
  scene_options.num_points = 1500;
  scene_options.seed = seed;
  const testing_util::Scene scene = testing_util::MakeScene(scene_options);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> u(0.0, testing_util::kWidth);
  std::uniform_real_distribution<double> v(0.0, testing_util::kHeight);
  PoseStep step;
  step.camera = scene.camera;
  step.truth = scene.cam_from_world[2];
  step.start = testing_util::Perturb(step.truth, 0.03, 0.5, &rng);
  for (const BundleProblem::Obs& o : scene.observations) {
    if (o.pose != 2 || step.observations.size() >= kPoseMatches) continue;
    Observation obs = o.obs;
    testing_util::AddNoise(1.0, &obs, &rng);
    if (step.observations.size() % 10 == 3) {
      obs.uv = Eigen::Vector2d(u(rng), v(rng));
      if (obs.IsStereo()) obs.u_right = std::max(0.0, obs.uv.x() - 20.0);
    }
    step.points.push_back(scene.points[o.point]);
    step.observations.push_back(obs);
  }
  return step;
}

void BM_PoseOptimization(benchmark::State& state) {
  try {
    const PoseStep step = MakePoseStep(21);
    DCSLAM_CHECK(step.observations.size() == kPoseMatches,
                 "pose benchmark: scene gave only " << step.observations.size()
                                                    << " matches");
    const PoseOptimizerOptions options;
    Rigid3d pose;
    PoseOptimizerResult result;
    for (auto _ : state) {
      pose = step.start;
      std::vector<char> is_outlier;
      result = OptimizePose(step.camera, step.points, step.observations,
                            options, &pose, &is_outlier);
      benchmark::DoNotOptimize(pose.translation.data());
    }
    const double error_m = testing_util::PositionError(pose, step.truth);
    if (error_m > 0.01 || result.num_inliers < 0.8 * kPoseMatches) {
      state.SkipWithError(("pose optimization ended " +
                           std::to_string(error_m) + " m from the truth with " +
                           std::to_string(result.num_inliers) + " inliers")
                              .c_str());
      return;
    }
    state.counters["inliers"] = result.num_inliers;
    state.counters["matches/s"] = benchmark::Counter(
        kPoseMatches, benchmark::Counter::kIsIterationInvariantRate);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

}  // namespace

void RegisterOptimizationBenchmarks() {
  benchmark::RegisterBenchmark("BM_LocalBundleAdjustment/30kf_2000pts",
                               BM_LocalBundleAdjustment)
      ->ArgName("iterations")
      ->Arg(1)
      ->Arg(5)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_PoseOptimization/300_matches",
                               BM_PoseOptimization)
      ->Unit(benchmark::kMillisecond);
}

}  // namespace dcslam
