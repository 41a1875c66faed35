// Loop closing on synthetic stereo maps: drift correction of a loop in one
// frame group, the drift-plausibility gate, merging a private sub-map, no
// loop between unrelated places, determinism.
#include "slam_frontend/localization/loop_closer.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/localization/loop_closer_test_scene.h"

namespace dcslam {
namespace {

using namespace loop_test;  // NOLINT: test-only helpers.

// Feeds every keyframe in id order, as local mapping would, and runs the
// queue on this thread (no lock held here).
LoopCloserStats RunLoopClosing(LoopScene* scene,
                               const LoopCloserOptions& options = {}) {
  LoopCloser closer(options, &scene->map(), &scene->vocabulary());
  for (const auto& keyframe : scene->keyframes()) {
    closer.InsertKeyframe(keyframe);
    closer.ProcessQueued();
  }
  return closer.stats();
}

std::vector<Rigid3d> CurrentPoses(const LoopScene& scene) {
  std::vector<Rigid3d> poses;
  for (const auto& keyframe : scene.keyframes()) {
    poses.push_back(keyframe->cam_from_world);
  }
  return poses;
}

void PrintStats(const char* name, const LoopCloserStats& s) {
  std::printf(
      "%s: queries %d candidates %d verified %d rejected_drift %d loops %d "
      "merges %d gba %d\n",
      name, s.num_queries, s.num_candidates, s.num_verified,
      s.num_rejected_drift, s.num_loops_corrected, s.num_submap_merges,
      s.num_global_bundle_adjustments);
}

void PrintErrors(const char* name, const PoseErrors& e) {
  std::printf("%s: rms %.4f m, max %.4f m, max %.3f deg\n", name, e.rms_m,
              e.max_m, e.max_deg);
}

// One lap and 80 deg more around a 4 m circle (~31 m), keyframes every 10
// deg (0.7 m), with odometry drift of ~2.5% of the path at the loop.
SceneOptions DriftingLoopOptions() {
  SceneOptions options;
  options.drift_yaw_deg_per_step = 0.08;
  options.drift_scale = 0.01;
  return options;
}

size_t CountLoopEdges(const LoopScene& scene) {
  size_t count = 0;
  for (const auto& keyframe : scene.keyframes()) {
    count += keyframe->loop_edges().size();
  }
  return count;
}

TEST(LoopCloser, CorrectsDriftOfALoopInOneFrameGroup) {
  Timer timer;
  LoopScene scene(DriftingLoopOptions(), Arc(0, 440, 10));
  const double build_ms = timer.ElapsedMs();
  const PoseErrors before =
      ComputeErrors(scene.initial_estimates(), scene.truth());
  const size_t landmarks_before = scene.map().NumLandmarks();
  const LoopCloserStats stats = RunLoopClosing(&scene);
  const PoseErrors after = ComputeErrors(CurrentPoses(scene), scene.truth());
  std::printf("build %.0f ms, loop closing %.0f ms\n", build_ms,
              timer.ElapsedMs() - build_ms);
  PrintStats("drifting loop", stats);
  PrintErrors("before", before);
  PrintErrors("after", after);
  std::printf("landmarks %zu -> %zu, loop edges %zu, epoch %lu\n",
              landmarks_before, scene.map().NumLandmarks(),
              CountLoopEdges(scene),
              static_cast<unsigned long>(scene.map().correction_epoch));

  EXPECT_GE(stats.num_loops_corrected, 1);
  EXPECT_EQ(stats.num_submap_merges, 0);
  EXPECT_LT(scene.map().NumLandmarks(), landmarks_before);
  EXPECT_GT(before.max_m, 0.3);  // The drift is there to correct.
  EXPECT_LT(after.rms_m, before.rms_m / 4.0);
  EXPECT_LT(after.max_m, before.max_m / 4.0);
  EXPECT_GT(CountLoopEdges(scene), 0u);
  EXPECT_GT(scene.map().correction_epoch, 0u);
}

}  // namespace
}  // namespace dcslam
