// Loop closing on synthetic stereo maps (see loop_closer_test_scene.h): drift
// correction of a loop in one frame group, the essential graph on its own,
// the drift-plausibility gate, merging a private sub-map, no loop between
// unrelated places, determinism and the threaded entry point.
#include "slam_frontend/localization/loop_closer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <thread>
#include <unordered_map>

#include "colmap_ext/util/check.h"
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

void ExpectSamePoses(const std::vector<Rigid3d>& a,
                     const std::vector<Rigid3d>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].ToMatrix(), b[k].ToMatrix()) << "keyframe " << k;
  }
}

void PrintStats(const char* name, const LoopCloserStats& s) {
  std::printf(
      "%s: queries %d candidates %d verified %d rejected_drift %d loops %d "
      "merges %d global BAs %d\n",
      name, s.num_queries, s.num_candidates, s.num_verified,
      s.num_rejected_drift, s.num_loops_corrected, s.num_submap_merges,
      s.num_global_bundle_adjustments);
}

void PrintErrors(const char* name, const PoseErrors& e) {
  std::printf("  %s: rms %.4f m, max %.4f m, max %.3f deg\n", name, e.rms_m,
              e.max_m, e.max_deg);
}

// Loop edges as (newer, older) keyframe ids.
std::vector<std::pair<uint64_t, uint64_t>> LoopEdges(const LoopScene& scene) {
  std::vector<std::pair<uint64_t, uint64_t>> edges;
  for (const auto& keyframe : scene.keyframes()) {
    for (const auto& [id, other] : keyframe->loop_edges()) {
      if (id < keyframe->id()) edges.emplace_back(keyframe->id(), id);
    }
  }
  return edges;
}

// RMS left-image reprojection error (px) of every observation.
double RmsReprojectionPx(const LoopScene& scene) {
  double sum = 0.0;
  size_t n = 0;
  for (const auto& keyframe : scene.keyframes()) {
    for (size_t i = 0; i < keyframe->size(); ++i) {
      const auto& landmark = keyframe->landmark(i);
      if (landmark == nullptr || landmark->bad) continue;
      const Eigen::Vector2d uv = keyframe->camera().Project(
          keyframe->cam_from_world * landmark->position);
      sum += (uv - keyframe->features().points[i].cast<double>()).squaredNorm();
      ++n;
    }
  }
  return n == 0 ? 0.0 : std::sqrt(sum / n);
}

// Keyframes whose parent chain comes back to themselves (the spanning tree
// must stay a tree).
std::vector<uint64_t> KeyframesInParentCycles(const LoopScene& scene) {
  std::vector<uint64_t> cyclic;
  for (const auto& keyframe : scene.keyframes()) {
    const Keyframe* kf = keyframe->parent().get();
    for (size_t steps = 0; kf != nullptr && steps <= scene.keyframes().size();
         ++steps, kf = kf->parent().get()) {
      if (kf == keyframe.get()) {
        cyclic.push_back(keyframe->id());
        break;
      }
    }
  }
  return cyclic;
}

struct FusionCounts {
  int fused = 0;              // Landmarks replaced by another one.
  int wrong = 0;              // ... by one of another scene point.
  int duplicated_points = 0;  // Points with more than one live landmark.
};

FusionCounts CountFusions(const LoopScene& scene) {
  std::unordered_map<const Landmark*, int> point_of;
  const auto& created = scene.created_landmarks();
  for (size_t i = 0; i < created.size(); ++i) {
    point_of[created[i].get()] = scene.PointOf(i);
  }
  FusionCounts counts;
  std::map<int, int> live_per_point;
  for (size_t i = 0; i < created.size(); ++i) {
    std::shared_ptr<Landmark> survivor = created[i];
    for (int hops = 0; survivor->replaced_by != nullptr && hops < 100; ++hops) {
      survivor = survivor->replaced_by;
    }
    if (survivor != created[i]) {
      ++counts.fused;
      if (point_of[survivor.get()] != scene.PointOf(i)) ++counts.wrong;
    } else if (!created[i]->bad) {
      ++live_per_point[scene.PointOf(i)];
    }
  }
  for (const auto& [point, live] : live_per_point) {
    if (live > 1) ++counts.duplicated_points;
  }
  return counts;
}

// One lap and 80 deg more around a 4 m circle, keyframes every 10 deg
// (0.7 m). The odometry drifts by 0.15 deg of yaw and 2% of scale per step:
// 0.45 m (2.1% of the 22 m path) and 4.5 deg when the lap closes.
SceneOptions DriftingLoopOptions() {
  SceneOptions options;
  options.drift_yaw_deg_per_step = 0.15;
  options.drift_scale = 0.02;
  return options;
}

TEST(LoopCloser, CorrectsTheDriftOfALoopInOneFrameGroup) {
  LoopScene scene(DriftingLoopOptions(), Arc(0, 440, 10));
  const PoseErrors before =
      ComputeErrors(scene.initial_estimates(), scene.truth());
  const size_t landmarks_before = scene.map().NumLandmarks();
  const FusionCounts duplicates_before = CountFusions(scene);
  const double reprojection_before = RmsReprojectionPx(scene);
  const LoopCloserStats stats = RunLoopClosing(&scene);
  const PoseErrors after = ComputeErrors(CurrentPoses(scene), scene.truth());
  const FusionCounts fusions = CountFusions(scene);

  PrintStats("drifting loop", stats);
  PrintErrors("before", before);
  PrintErrors("after", after);
  std::printf(
      "  landmarks %zu -> %zu, fused %d (%d wrong), duplicated points %d -> "
      "%d, reprojection %.2f -> %.2f px, epoch %lu\n",
      landmarks_before, scene.map().NumLandmarks(), fusions.fused,
      fusions.wrong, duplicates_before.duplicated_points,
      fusions.duplicated_points, reprojection_before, RmsReprojectionPx(scene),
      static_cast<unsigned long>(scene.map().correction_epoch));
  for (const auto& [a, b] : LoopEdges(scene)) {
    std::printf("  loop edge %lu - %lu\n", static_cast<unsigned long>(a),
                static_cast<unsigned long>(b));
  }

  EXPECT_GE(stats.num_loops_corrected, 1);
  EXPECT_EQ(stats.num_submap_merges, 0);
  EXPECT_GE(stats.num_global_bundle_adjustments, 1);
  EXPECT_GT(before.max_m, 0.3);  // There is drift to correct.
  EXPECT_LT(after.rms_m, before.rms_m / 4.0);
  EXPECT_LT(after.max_m, before.max_m / 4.0);
  EXPECT_LT(after.max_m, 0.06);
  EXPECT_LT(after.max_deg, 0.5);
  EXPECT_LT(scene.map().NumLandmarks(), landmarks_before);
  EXPECT_GT(fusions.fused, 200);
  EXPECT_LE(fusions.wrong, fusions.fused / 50);
  // Duplicates of the loops' neighbourhoods (later keyframes keep theirs:
  // in a live run they would be tracked on the corrected map instead).
  EXPECT_LT(fusions.duplicated_points,
            duplicates_before.duplicated_points * 3 / 4);
  EXPECT_FALSE(LoopEdges(scene).empty());
  EXPECT_GT(scene.map().correction_epoch, 0u);
}

// Without the global BA, the essential graph alone must keep each loop's
// verified constraint and spread the rest of the drift.
//
// FAILS (bug in loop_optimization.cc, OptimizeEssentialGraph): the
// covisibility edges (weight >= min_essential_weight, lines 106-110) are
// added before the loop's new links (lines 112-119), and add_edge drops a
// pair already added (line 88). After the fusion, a new link's covisibility
// weight often reaches 100 (here 33 of the 87 links of the second loop), so
// it enters with measured[] = the pose *before* the correction: the drift
// the loop is meant to remove. The second loop then rotates keyframes 0..4
// by 3.5-4.3 deg and leaves its loop pair 0.13 m / 2.7 deg off (0.035 m /
// 1.0 deg with the fix). Fix: add the new links first (as ORB-SLAM2's
// sInsertedEdges), or skip covisibility pairs that are new links.
TEST(LoopCloser, EssentialGraphKeepsTheLoopConstraints) {
  LoopScene scene(DriftingLoopOptions(), Arc(0, 440, 10));
  const PoseErrors before =
      ComputeErrors(scene.initial_estimates(), scene.truth());
  LoopCloserOptions options;
  options.global_bundle_adjustment = false;
  const LoopCloserStats stats = RunLoopClosing(&scene, options);
  const PoseErrors after = ComputeErrors(CurrentPoses(scene), scene.truth());
  PrintStats("essential graph only", stats);
  PrintErrors("before", before);
  PrintErrors("after", after);
  EXPECT_GE(stats.num_loops_corrected, 1);
  EXPECT_EQ(stats.num_global_bundle_adjustments, 0);
  EXPECT_LT(after.rms_m, before.rms_m / 1.6);
  for (const auto& [a, b] : LoopEdges(scene)) {
    const Rigid3d estimated = scene.keyframes()[a]->cam_from_world *
                              scene.keyframes()[b]->cam_from_world.Inverse();
    const Rigid3d truth = scene.truth()[a] * scene.truth()[b].Inverse();
    const double error_m = (estimated.translation - truth.translation).norm();
    const double error_deg = ComputeErrors({estimated}, {truth}).max_deg;
    std::printf("  loop %lu - %lu: relative error %.3f m, %.2f deg\n",
                static_cast<unsigned long>(a), static_cast<unsigned long>(b),
                error_m, error_deg);
    EXPECT_LT(error_m, 0.06) << "loop " << a << " - " << b;
    EXPECT_LT(error_deg, 1.5) << "loop " << a << " - " << b;
  }
}

// No odometry drift, but the estimate jumps by 1.5 m at keyframe 20 (no
// landmark survives the jump): the loop over the jump (~2 m of path) and the
// lap's loop (~24 m, allowance 1.2 m) both imply implausible corrections.
LoopScene MakeJumpScene() {
  SceneOptions options;
  options.segment_frames = {Rigid3d(), Rigid3d(Eigen::Quaterniond::Identity(),
                                               Eigen::Vector3d(1.5, 0.0, 0.0))};
  std::vector<KeyframeSpec> specs = Arc(0, 190, 10, /*segment=*/0);
  for (const KeyframeSpec& spec : Arc(200, 440, 10, /*segment=*/1)) {
    specs.push_back(spec);
  }
  return LoopScene(options, specs);
}

TEST(LoopCloser, DriftGateRejectsImplausibleCorrections) {
  LoopScene scene = MakeJumpScene();
  const size_t landmarks_before = scene.map().NumLandmarks();
  const LoopCloserStats stats = RunLoopClosing(&scene);
  PrintStats("jump", stats);
  EXPECT_GT(stats.num_rejected_drift, 0);
  EXPECT_EQ(stats.num_verified, 0);
  EXPECT_EQ(stats.num_loops_corrected, 0);
  EXPECT_EQ(stats.num_submap_merges, 0);
  EXPECT_EQ(scene.map().correction_epoch, 0u);
  EXPECT_EQ(scene.map().NumLandmarks(), landmarks_before);
  EXPECT_TRUE(LoopEdges(scene).empty());
  ExpectSamePoses(CurrentPoses(scene), scene.initial_estimates());
}

// The same loops pass verification: only the gate stopped them.
//
// FAILS on the final error (same bug as EssentialGraphKeepsTheLoopConstraints:
// 4 of the 28 new links of the jump loop 22-19 enter the essential graph
// with the pre-correction 1.5 m offset). The compromise turns the whole map,
// keyframe 0 included, by 5.9 deg; the global BA then holds keyframe 0 where
// the essential graph left it: 0.60 m rms / 0.90 m max off the truth (9 mm
// rms / 15 mm max with the new links added first).
TEST(LoopCloser, DriftGateIsWhatStopsTheJumpLoops) {
  LoopScene scene = MakeJumpScene();
  LoopCloserOptions options;
  options.min_drift_allowance_m = 2.0;
  const LoopCloserStats stats = RunLoopClosing(&scene, options);
  const PoseErrors after = ComputeErrors(CurrentPoses(scene), scene.truth());
  PrintStats("jump, 2 m allowance", stats);
  PrintErrors("after", after);
  EXPECT_EQ(stats.num_rejected_drift, 0);
  EXPECT_GE(stats.num_loops_corrected, 1);
  EXPECT_LT(after.max_m, 0.1);  // The jump was an error of the estimate.
}

// The root map covers 0..200 deg (keyframes 0..20); tracking is lost, and
// a private sub-map (keyframes 21..36) starts at 300 deg in an arbitrary
// frame (15 deg, 2.5 m off) and comes back over the root's points.
constexpr size_t kNumRootKeyframes = 21;

LoopScene MakeMergeScene() {
  SceneOptions options;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1.0, 0.1).normalized();
  options.segment_frames = {
      Rigid3d(),
      Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(15.0 * kDegToRad, axis)),
              Eigen::Vector3d(2.0, 0.3, -1.5))};
  std::vector<KeyframeSpec> specs = Arc(0, 200, 10, 0, 0);
  for (const KeyframeSpec& spec : Arc(300, 450, 10, 1, 1)) {
    specs.push_back(spec);
  }
  return LoopScene(options, specs);
}

TEST(LoopCloser, MergesAPrivateSubMapIntoTheRoot) {
  LoopScene scene = MakeMergeScene();
  const size_t num_root = kNumRootKeyframes;
  const size_t num_keyframes = scene.keyframes().size();
  ASSERT_EQ(scene.map().submaps().size(), 2u);
  ASSERT_FALSE(scene.map().submap(1).registered);
  ASSERT_NE(scene.map().FrameGroup(1), scene.map().FrameGroup(0));
  const auto errors = [&](const std::vector<Rigid3d>& poses, size_t begin,
                          size_t end) {
    return ComputeErrors(
        std::vector<Rigid3d>(poses.begin() + begin, poses.begin() + end),
        std::vector<Rigid3d>(scene.truth().begin() + begin,
                             scene.truth().begin() + end));
  };
  const PoseErrors before =
      errors(scene.initial_estimates(), num_root, num_keyframes);
  const LoopCloserStats stats = RunLoopClosing(&scene);
  const std::vector<Rigid3d> poses = CurrentPoses(scene);
  const PoseErrors after = errors(poses, num_root, num_keyframes);
  const PoseErrors root = errors(poses, 0, num_root);
  const FusionCounts fusions = CountFusions(scene);
  PrintStats("merge", stats);
  PrintErrors("private before", before);
  PrintErrors("private after", after);
  PrintErrors("root after", root);
  std::printf("  fused %d (%d wrong)\n", fusions.fused, fusions.wrong);
  for (const auto& [a, b] : LoopEdges(scene)) {
    std::printf("  loop edge %lu - %lu\n", static_cast<unsigned long>(a),
                static_cast<unsigned long>(b));
  }

  EXPECT_EQ(stats.num_submap_merges, 1);
  EXPECT_EQ(scene.map().FrameGroup(1), scene.map().FrameGroup(0));
  EXPECT_EQ(scene.map().EffectiveSubMap(1), 0);
  EXPECT_GT(before.max_m, 1.0);
  EXPECT_LT(after.max_m, 0.03);
  EXPECT_LT(after.max_deg, 0.3);
  EXPECT_LT(root.max_m, 0.03);  // The root did not move with it.
  EXPECT_LT(root.max_deg, 0.5);
  EXPECT_GT(fusions.fused, 50);
  EXPECT_LE(fusions.wrong, fusions.fused / 50);
  EXPECT_FALSE(LoopEdges(scene).empty());
}

// FAILS (bug in map/keyframe.cc:70 and 85-98, Keyframe::UpdateConnections,
// reached through loop_correction.cc:101 and :59): a sub-map's first keyframe
// has no shared landmark when local mapping connects it, so its first call
// returns at "if (counts.empty()) return;" before has_been_connected_ is set.
// When MergeGroups (or CorrectLoop) later updates its connections, it takes its
// best covisible of the same sub-map as parent: its own child. Here keyframe
// 21 (the private sub-map's first) and 22 become each other's parent. The
// root also loses the protection Map::EraseKeyframe gives parentless
// keyframes; culling one of the pair then makes the other its own parent
// (ReassignChildren falls back to the culled keyframe's parent), and
// Keyframe::CurrentCamFromWorld of a culled keyframe would recurse forever.
// Fix: set has_been_connected_ before the early return (a sub-map's first
// keyframe stays its tree's root), or only accept a parent with a smaller
// id.
TEST(LoopCloser, MergeKeepsTheSpanningTreeATree) {
  LoopScene scene = MakeMergeScene();
  ASSERT_EQ(scene.keyframes()[kNumRootKeyframes]->parent(), nullptr);
  ASSERT_TRUE(KeyframesInParentCycles(scene).empty());
  const LoopCloserStats stats = RunLoopClosing(&scene);
  ASSERT_EQ(stats.num_submap_merges, 1);
  for (const uint64_t id : KeyframesInParentCycles(scene)) {
    ADD_FAILURE() << "keyframe " << id << " is in a parent cycle (parent "
                  << scene.keyframes()[id]->parent()->id() << ")";
  }
}

// From 200 deg on, the camera sees another set of points (unrelated
// descriptors from the same word distribution) where it first saw the
// other: the second pass has nothing to close, however similar the BoW.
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
  // The scene does make BoW propose candidates, so verification is
  // exercised.
  EXPECT_GT(stats.num_candidates, 0);
  EXPECT_EQ(stats.num_verified, 0);
  EXPECT_EQ(stats.num_loops_corrected, 0);
  EXPECT_EQ(stats.num_submap_merges, 0);
  EXPECT_EQ(scene.map().correction_epoch, 0u);
  EXPECT_EQ(scene.map().NumLandmarks(), landmarks_before);
  ExpectSamePoses(CurrentPoses(scene), scene.initial_estimates());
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
  ExpectSamePoses(poses[0], poses[1]);
}

// Run() on its own thread until Finish() does what ProcessQueued() does.
TEST(LoopCloser, ThreadedRunMatchesProcessQueued) {
  LoopScene queued(DriftingLoopOptions(), Arc(0, 440, 10));
  const LoopCloserStats queued_stats = RunLoopClosing(&queued);

  LoopScene threaded(DriftingLoopOptions(), Arc(0, 440, 10));
  LoopCloser closer(LoopCloserOptions(), &threaded.map(),
                    &threaded.vocabulary());
  std::thread thread([&closer] { closer.Run(); });
  for (const auto& keyframe : threaded.keyframes()) {
    closer.InsertKeyframe(keyframe);
  }
  closer.Finish();
  thread.join();
  EXPECT_EQ(closer.stats().num_loops_corrected,
            queued_stats.num_loops_corrected);
  EXPECT_EQ(closer.stats().num_queries, queued_stats.num_queries);
  ExpectSamePoses(CurrentPoses(threaded), CurrentPoses(queued));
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
  options.projection_radius = -1.0f;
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
