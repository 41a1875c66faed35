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
  options.drift_yaw_deg_per_step = 0.15;
  options.drift_scale = 0.02;
  return options;
}

size_t CountLoopEdges(const LoopScene& scene) {
  size_t count = 0;
  for (const auto& keyframe : scene.keyframes()) {
    count += keyframe->loop_edges().size();
    for (const auto& [id, other] : keyframe->loop_edges()) {
      if (id < keyframe->id()) {
        std::printf("loop edge %lu - %lu\n",
                    static_cast<unsigned long>(keyframe->id()),
                    static_cast<unsigned long>(id));
      }
    }
  }
  return count;
}

// RMS reprojection error (left image, px) of every observation: how
// consistent the map is locally.
double RmsReprojectionPx(const LoopScene& scene) {
  double sum = 0.0;
  size_t n = 0;
  for (const auto& keyframe : scene.keyframes()) {
    for (size_t i = 0; i < keyframe->size(); ++i) {
      const auto& landmark = keyframe->landmark(i);
      if (landmark == nullptr || landmark->bad) continue;
      const Eigen::Vector2d uv = keyframe->camera().Project(
          keyframe->cam_from_world * landmark->position);
      sum += (uv - keyframe->features().points[i].cast<double>())
                 .squaredNorm();
      ++n;
    }
  }
  return n == 0 ? 0.0 : std::sqrt(sum / n);
}

TEST(LoopCloser, CorrectsDriftOfALoopInOneFrameGroup) {
  Timer timer;
  LoopScene scene(DriftingLoopOptions(), Arc(0, 440, 10));
  const double build_ms = timer.ElapsedMs();
  const PoseErrors before =
      ComputeErrors(scene.initial_estimates(), scene.truth());
  const size_t landmarks_before = scene.map().NumLandmarks();
  std::printf("reprojection before %.2f px\n", RmsReprojectionPx(scene));
  for (size_t k = 0; k < scene.truth().size(); k += 5) {
    const PoseErrors e = ComputeErrors({scene.initial_estimates()[k]}, {scene.truth()[k]});
    std::printf("kf %zu initial error %.3f m %.2f deg\n", k, e.max_m, e.max_deg);
  }
  const LoopCloserStats stats = RunLoopClosing(&scene);
  std::printf("reprojection after %.2f px\n", RmsReprojectionPx(scene));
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

TEST(LoopCloser, EssentialGraphAloneReducesDrift) {
  LoopScene scene(DriftingLoopOptions(), Arc(0, 440, 10));
  const PoseErrors before =
      ComputeErrors(scene.initial_estimates(), scene.truth());
  LoopCloserOptions options;
  options.global_bundle_adjustment = false;
  if (getenv("ONE_LOOP")) options.min_keyframes_between_loops = 100;
  const LoopCloserStats stats = RunLoopClosing(&scene, options);
  if (getenv("PER_KF")) for (size_t k = 0; k < scene.truth().size(); k += 2) {
    const PoseErrors e = ComputeErrors({scene.keyframes()[k]->cam_from_world}, {scene.truth()[k]});
    const PoseErrors e0 = ComputeErrors({scene.initial_estimates()[k]}, {scene.truth()[k]});
    std::printf("kf %zu error %.3f m %.2f deg (initial %.3f m %.2f deg)\n", k, e.max_m, e.max_deg, e0.max_m, e0.max_deg);
  }
  const PoseErrors after = ComputeErrors(CurrentPoses(scene), scene.truth());
  PrintStats("essential graph only", stats);
  PrintErrors("before", before);
  PrintErrors("after", after);
  std::printf("reprojection after %.2f px\n", RmsReprojectionPx(scene));
  CountLoopEdges(scene);
  for (const auto& keyframe : scene.keyframes()) {
    for (const auto& [id, other] : keyframe->loop_edges()) {
      if (id > keyframe->id()) continue;
      const Rigid3d est = keyframe->cam_from_world * other->cam_from_world.Inverse();
      const Rigid3d tru = scene.truth()[keyframe->id()] * scene.truth()[id].Inverse();
      const PoseErrors e = ComputeErrors({est}, {tru});
      std::printf("loop %lu-%lu relative error %.3f m %.2f deg\n", (unsigned long)keyframe->id(), (unsigned long)id, (est.translation - tru.translation).norm(), e.max_deg);
    }
  }
  EXPECT_GE(stats.num_loops_corrected, 1);
  EXPECT_EQ(stats.num_global_bundle_adjustments, 0);
  EXPECT_LT(after.rms_m, before.rms_m / 3.0);
}

// No odometry drift, but the estimate jumps by 1.5 m at keyframe 20 (its
// landmarks do not survive the jump): the loop over the jump (a few metres
// of path) and the lap's loop (~22 m) both imply an implausible correction.
TEST(LoopCloser, DriftGateRejectsImplausibleCorrections) {
  SceneOptions options;
  options.segment_frames = {Rigid3d(),
                            Rigid3d(Eigen::Quaterniond::Identity(),
                                    Eigen::Vector3d(1.5, 0.0, 0.0))};
  std::vector<KeyframeSpec> specs = Arc(0, 190, 10, /*segment=*/0);
  for (const KeyframeSpec& spec : Arc(200, 440, 10, /*segment=*/1)) {
    specs.push_back(spec);
  }
  LoopScene scene(options, specs);
  const size_t landmarks_before = scene.map().NumLandmarks();
  const LoopCloserStats stats = RunLoopClosing(&scene);
  PrintStats("jump", stats);
  EXPECT_GT(stats.num_rejected_drift, 0);
  EXPECT_EQ(stats.num_loops_corrected, 0);
  EXPECT_EQ(stats.num_submap_merges, 0);
  EXPECT_EQ(scene.map().correction_epoch, 0u);
  EXPECT_EQ(scene.map().NumLandmarks(), landmarks_before);
  EXPECT_EQ(CountLoopEdges(scene), 0u);
  const std::vector<Rigid3d> poses = CurrentPoses(scene);
  for (size_t k = 0; k < poses.size(); ++k) {
    EXPECT_EQ(poses[k].ToMatrix(), scene.initial_estimates()[k].ToMatrix())
        << "keyframe " << k;
  }
}

// The root map covers 0..200 deg; tracking is lost, and a private sub-map
// starts at 270 deg in an arbitrary frame and comes back over the root's
// points.
TEST(LoopCloser, MergesAPrivateSubMapIntoTheRoot) {
  SceneOptions options;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1.0, 0.1).normalized();
  options.segment_frames = {
      Rigid3d(), Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(
                             15.0 * kDegToRad, axis)),
                         Eigen::Vector3d(2.0, 0.3, -1.5))};
  std::vector<KeyframeSpec> specs = Arc(0, 200, 10, 0, 0);
  for (const KeyframeSpec& spec : Arc(270, 450, 10, 1, 1)) {
    specs.push_back(spec);
  }
  LoopScene scene(options, specs);
  ASSERT_EQ(scene.map().submaps().size(), 2u);
  ASSERT_FALSE(scene.map().submap(1).registered);
  ASSERT_NE(scene.map().FrameGroup(1), scene.map().FrameGroup(0));
  std::vector<size_t> private_keyframes;
  for (size_t k = 0; k < specs.size(); ++k) {
    if (specs[k].submap == 1) private_keyframes.push_back(k);
  }
  const auto errors_of = [&](const std::vector<Rigid3d>& poses) {
    std::vector<Rigid3d> estimated, truth;
    for (const size_t k : private_keyframes) {
      estimated.push_back(poses[k]);
      truth.push_back(scene.truth()[k]);
    }
    return ComputeErrors(estimated, truth);
  };
  const PoseErrors before = errors_of(scene.initial_estimates());
  const LoopCloserStats stats = RunLoopClosing(&scene);
  const std::vector<Rigid3d> poses = CurrentPoses(scene);
  const PoseErrors after = errors_of(poses);
  const PoseErrors root = ComputeErrors(
      std::vector<Rigid3d>(poses.begin(), poses.begin() + 21),
      std::vector<Rigid3d>(scene.truth().begin(), scene.truth().begin() + 21));
  PrintStats("merge", stats);
  PrintErrors("private before", before);
  PrintErrors("private after", after);
  PrintErrors("root after", root);
  CountLoopEdges(scene);
  EXPECT_EQ(stats.num_submap_merges, 1);
  EXPECT_EQ(scene.map().FrameGroup(1), scene.map().FrameGroup(0));
  EXPECT_EQ(scene.map().EffectiveSubMap(1), 0);
  EXPECT_GT(before.max_m, 1.0);
  EXPECT_LT(after.max_m, 0.03);
  EXPECT_LT(after.max_deg, 0.3);
  EXPECT_LT(root.max_m, 0.03);
  EXPECT_GT(CountLoopEdges(scene), 0u);
}

// The second half of the path sees another set of points (unrelated
// descriptors from the same word distribution) where the first half saw
// the first set: nothing to close, however similar the BoW scores.
TEST(LoopCloser, NoLoopBetweenUnrelatedPlaces) {
  SceneOptions options;
  options.num_tags = 2;
  std::vector<KeyframeSpec> specs = Arc(0, 440, 10);
  for (KeyframeSpec& spec : specs) {
    spec.visible_tags = spec.phi_deg < 150 ? 1u : spec.phi_deg < 200 ? 3u : 2u;
  }
  LoopScene scene(options, specs);
  const size_t landmarks_before = scene.map().NumLandmarks();
  const LoopCloserStats stats = RunLoopClosing(&scene);
  PrintStats("unrelated", stats);
  EXPECT_GT(stats.num_queries, 20);
  EXPECT_EQ(stats.num_verified, 0);
  EXPECT_EQ(stats.num_loops_corrected, 0);
  EXPECT_EQ(stats.num_submap_merges, 0);
  EXPECT_EQ(scene.map().correction_epoch, 0u);
  EXPECT_EQ(scene.map().NumLandmarks(), landmarks_before);
  const std::vector<Rigid3d> poses = CurrentPoses(scene);
  for (size_t k = 0; k < poses.size(); ++k) {
    EXPECT_EQ(poses[k].ToMatrix(), scene.initial_estimates()[k].ToMatrix())
        << "keyframe " << k;
  }
}

TEST(LoopCloser, IsDeterministic) {
  std::vector<std::vector<Rigid3d>> poses;
  std::vector<size_t> landmarks;
  for (int run = 0; run < 2; ++run) {
    LoopScene scene(DriftingLoopOptions(), Arc(0, 440, 10));
    const LoopCloserStats stats = RunLoopClosing(&scene);
    ASSERT_GE(stats.num_loops_corrected, 1);
    poses.push_back(CurrentPoses(scene));
    landmarks.push_back(scene.map().NumLandmarks());
  }
  EXPECT_EQ(landmarks[0], landmarks[1]);
  ASSERT_EQ(poses[0].size(), poses[1].size());
  for (size_t k = 0; k < poses[0].size(); ++k) {
    EXPECT_EQ(poses[0][k].ToMatrix(), poses[1][k].ToMatrix())
        << "keyframe " << k;
  }
}

TEST(LoopCloserOptions, CheckRejectsBadValues) {
  EXPECT_NO_THROW(LoopCloserOptions().Check());
  LoopCloserOptions options;
  options.consistency = 0;
  EXPECT_THROW(options.Check(), Error);
  options = LoopCloserOptions();
  options.max_drift_fraction = 0.0;
  EXPECT_THROW(options.Check(), Error);
  options = LoopCloserOptions();
  options.min_merge_inliers = 0;
  Map map;
  const Vocabulary vocabulary = Vocabulary::Train(
      {{OrbDescriptor{1, 2, 3, 4}, OrbDescriptor{5, 6, 7, 8}}},
      VocabularyOptions());
  EXPECT_THROW(LoopCloser(options, &map, &vocabulary), Error);
}

}  // namespace
}  // namespace dcslam
