#include "slam_frontend/documentation/doc_tracker.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>

#include "colmap_ext/util/check.h"
#include "slam_frontend/documentation/doc_tracker_test_scene.h"
#include "slam_frontend/documentation/documentation_mapper.h"
#include "slam_frontend/localization/local_mapper.h"

namespace dcslam {
namespace {

using doc_tracker_test::Sequence;
using doc_tracker_test::SequenceOptions;

// Everything a run of the tracker over a sequence produced. The local
// mapper processes each keyframe right after its Track call, as
// documentation_mapper.cc does in its synchronous steps.
struct TrackedRun {
  std::unique_ptr<Map> map;
  std::vector<DocTrackResult> results;                        // Per frame.
  std::map<uint64_t, std::shared_ptr<Keyframe>> keyframe_of;  // Frame index.
  std::map<uint64_t, int> fragment_of;                        // Frame index.
  std::vector<int> ended;  // Fragment ids as they ended.
  int num_fragments = 0;
};

TrackedRun RunTracker(const Sequence& sequence,
                      const DocTrackerOptions& options) {
  TrackedRun run;
  run.map = std::make_unique<Map>();
  const TrajectoryPrior prior(&sequence.trajectory(), sequence.cam0_from_cam2(),
                              sequence.prior_offset_ns());
  LocalMapper mapper(DefaultDocumentationMapperOptions().mapping,
                     run.map.get());
  DocTracker tracker(options, run.map.get(), &prior, &sequence.vocabulary(),
                     &mapper);
  for (int k = 0; k < sequence.num_frames(); ++k) {
    DocTrackResult result = tracker.Track(sequence.frame(k));
    if (result.ended_fragment >= 0) run.ended.push_back(result.ended_fragment);
    for (const auto& keyframe : result.new_keyframes) {
      EXPECT_EQ(run.keyframe_of.count(keyframe->frame_index()), 0u)
          << "frame " << keyframe->frame_index() << " tracked twice";
      run.keyframe_of[keyframe->frame_index()] = keyframe;
      run.fragment_of[keyframe->frame_index()] = result.fragment_id;
    }
    run.results.push_back(std::move(result));
    mapper.ProcessQueued();
  }
  const int last = tracker.Finish();
  if (last >= 0) run.ended.push_back(last);
  run.num_fragments = tracker.num_fragments();
  return run;
}

// Frames [first, last] missing from the run's keyframes.
std::vector<int> Untracked(const TrackedRun& run, int first, int last) {
  std::vector<int> missing;
  for (int k = first; k <= last; ++k) {
    if (run.keyframe_of.count(k) == 0) missing.push_back(k);
  }
  return missing;
}

struct FragmentErrors {
  int num_keyframes = 0;
  // In the localization world frame, as the tracker placed them.
  double max_center_error_m = 0;
  double max_rotation_error_deg = 0;
  // Camera centres Sim3-aligned to the truth: truth ~ scale * est.
  double sim3_scale = 0;
  double sim3_rms_m = 0;
  double extent_m = 0;  // Largest distance between true centres.
};

FragmentErrors Evaluate(const Sequence& sequence, const TrackedRun& run,
                        int fragment) {
  std::vector<Eigen::Vector3d> estimated, truth;
  FragmentErrors errors;
  std::lock_guard<std::mutex> lock(run.map->mutex());
  for (const auto& [index, keyframe] : run.keyframe_of) {
    if (run.fragment_of.at(index) != fragment) continue;
    const Rigid3d& world_from_cam = sequence.truth(static_cast<int>(index));
    estimated.push_back(keyframe->Center());
    truth.push_back(world_from_cam.translation);
    errors.max_center_error_m = std::max(
        errors.max_center_error_m, (estimated.back() - truth.back()).norm());
    errors.max_rotation_error_deg =
        std::max(errors.max_rotation_error_deg,
                 keyframe->cam_from_world.rotation.angularDistance(
                     world_from_cam.rotation.conjugate()) *
                     180 / M_PI);
  }
  errors.num_keyframes = static_cast<int>(estimated.size());
  if (estimated.size() < 3) return errors;
  Eigen::Matrix3Xd src(3, estimated.size()), dst(3, truth.size());
  for (size_t i = 0; i < estimated.size(); ++i) {
    src.col(i) = estimated[i];
    dst.col(i) = truth[i];
    for (size_t j = 0; j < i; ++j) {
      errors.extent_m = std::max(errors.extent_m, (truth[i] - truth[j]).norm());
    }
  }
  const Eigen::Matrix4d sim3 = Eigen::umeyama(src, dst, true);
  errors.sim3_scale = sim3.block<3, 3>(0, 0).col(0).norm();
  const Eigen::Matrix3Xd aligned =
      (sim3.block<3, 3>(0, 0) * src).colwise() + sim3.block<3, 1>(0, 3);
  errors.sim3_rms_m = std::sqrt((aligned - dst).colwise().squaredNorm().mean());
  return errors;
}

void Print(const char* name, const FragmentErrors& e) {
  std::printf(
      "%s: %d keyframes, max centre error %.4f m, max rotation error %.3f "
      "deg, Sim3 scale %.4f, Sim3 RMS %.4f m over %.2f m\n",
      name, e.num_keyframes, e.max_center_error_m, e.max_rotation_error_deg,
      e.sim3_scale, e.sim3_rms_m, e.extent_m);
}

// Bounds for a well-tracked fragment (the tracker alone, no rescaling).
// Its metric scale comes from the first two images: the initialization's
// homography motion on bumpy ground turns by 0.02-0.25 deg too much or too
// little about the axis that trades off against the baseline, which at ~6
// deg parallax scales the fragment by up to ~4% (measured 0.9641-1.031
// depending on where the fragment starts; 0.9964 from frame 0). Without
// rescaling that error shows in the centres as scale error * distance.
void ExpectAccurate(const FragmentErrors& e, double scale_tolerance) {
  EXPECT_LT(e.sim3_rms_m, 0.002 * e.extent_m);
  EXPECT_NEAR(e.sim3_scale, 1.0, scale_tolerance);
  // The first image is placed 20 ms off along the path (~1 cm).
  EXPECT_LT(e.max_center_error_m, 0.02 + scale_tolerance * e.extent_m);
  EXPECT_LT(e.max_rotation_error_deg, 0.5);
}

TEST(DocTracker, GuidedModeTracksTheWholeSequence) {
  const Sequence sequence{SequenceOptions()};
  const TrackedRun run = RunTracker(sequence, DocTrackerOptions());
  EXPECT_EQ(run.num_fragments, 1);
  EXPECT_EQ(run.ended, std::vector<int>{0});  // Only by Finish().
  EXPECT_EQ(Untracked(run, 0, 39), std::vector<int>{});
  ASSERT_TRUE(run.results[1].new_fragment);  // Frames 0-1 initialized.
  EXPECT_NEAR(run.results[1].initial_baseline_m, 0.12, 0.02);
  const FragmentErrors errors = Evaluate(sequence, run, 0);
  Print("guided", errors);
  EXPECT_EQ(errors.num_keyframes, 40);
  ExpectAccurate(errors, 0.02);
}

SequenceOptions WithDropout(bool foreign) {
  SequenceOptions options;
  options.seed = 2;
  (foreign ? options.foreign_frames : options.empty_frames) = {20, 21};
  return options;
}

TEST(DocTracker, GuidedModeBridgesADropout) {
  for (const bool foreign : {false, true}) {
    SCOPED_TRACE(foreign ? "features of another place" : "no features");
    const Sequence sequence(WithDropout(foreign));
    DocTrackerOptions options;
    options.max_failed_frames = 4;
    const TrackedRun run = RunTracker(sequence, options);
    EXPECT_EQ(run.num_fragments, 1);
    // The dropout frames are never tracked, also not when retried.
    EXPECT_EQ(Untracked(run, 0, 39), (std::vector<int>{20, 21}));
    EXPECT_FALSE(run.results[20].tracked);
    EXPECT_FALSE(run.results[21].tracked);
    EXPECT_TRUE(run.results[22].tracked);
    const FragmentErrors errors = Evaluate(sequence, run, 0);
    Print("guided across a dropout", errors);
    ExpectAccurate(errors, 0.02);
  }
}

TEST(DocTracker, PaperModeEndsTheFragmentAtTheDropout) {
  const Sequence sequence(WithDropout(false));
  DocTrackerOptions options;
  options.trajectory_guided = false;
  const TrackedRun run = RunTracker(sequence, options);
  EXPECT_EQ(run.num_fragments, 2);
  EXPECT_EQ(run.ended, (std::vector<int>{0, 1}));
  EXPECT_EQ(run.results[20].ended_fragment, 0);
  EXPECT_EQ(Untracked(run, 0, 39), (std::vector<int>{20, 21}));
  for (int k = 0; k < 40; ++k) {
    if (k == 20 || k == 21) continue;
    EXPECT_EQ(run.fragment_of.at(k), k < 20 ? 0 : 1) << "frame " << k;
  }
  // Frame 22 is the new fragment's reference, 23 initializes it.
  EXPECT_TRUE(run.results[23].new_fragment);
  for (int fragment = 0; fragment < 2; ++fragment) {
    const FragmentErrors errors = Evaluate(sequence, run, fragment);
    Print(fragment == 0 ? "paper, before the dropout"
                        : "paper, after the dropout",
          errors);
    ExpectAccurate(errors, 0.05);
  }
}

// The camera rests for frames 0-2: frames 1 and 2 cannot initialize with
// frame 0 (no baseline); once the camera has moved and a later frame does,
// they are tracked from the new fragment.
TEST(DocTracker, FramesBeforeTheInitializationAreRetried) {
  SequenceOptions scene;
  scene.standing_start = true;
  scene.num_frames = 16;
  scene.seed = 3;
  const Sequence sequence(scene);
  const TrackedRun run = RunTracker(sequence, DocTrackerOptions());
  EXPECT_FALSE(run.results[1].tracked);
  EXPECT_FALSE(run.results[2].tracked);
  int init = -1;
  for (int k = 0; k < 16; ++k) {
    if (run.results[k].new_fragment) {
      init = k;
      break;
    }
  }
  ASSERT_GE(init, 3);
  std::printf("initialized at frame %d\n", init);
  std::vector<uint64_t> created;
  for (const auto& keyframe : run.results[init].new_keyframes) {
    created.push_back(keyframe->frame_index());
  }
  // The reference, the current frame, then the retried ones.
  ASSERT_GE(created.size(), 4u);
  EXPECT_EQ(created[0], 0u);
  EXPECT_EQ(created[1], static_cast<uint64_t>(init));
  for (int k = 1; k < init; ++k) {
    EXPECT_NE(std::find(created.begin(), created.end(), k), created.end())
        << "frame " << k << " not retried";
  }
  EXPECT_EQ(Untracked(run, 0, 15), std::vector<int>{});
  EXPECT_EQ(run.num_fragments, 1);
  std::lock_guard<std::mutex> lock(run.map->mutex());
  for (int k = 0; k <= init; ++k) {
    const Rigid3d& truth = sequence.truth(k);
    const Keyframe& keyframe = *run.keyframe_of.at(k);
    const double center_error = (keyframe.Center() - truth.translation).norm();
    const double rotation_error_deg =
        keyframe.cam_from_world.rotation.angularDistance(
            truth.rotation.conjugate()) *
        180 / M_PI;
    std::printf("frame %d: centre error %.4f m, rotation error %.3f deg\n", k,
                center_error, rotation_error_deg);
    EXPECT_LT(center_error, 0.02) << "frame " << k;
    EXPECT_LT(rotation_error_deg, 0.5) << "frame " << k;
  }
}

// Five images of another place end the guided fragment after four
// failures (20-23); 23 becomes the next reference, fails with 24 and 25 and
// is replaced by 26 (max_init_attempts 3), so 26-27 start fragment 1. Image
// 25, untracked so far, is then retried from 26.
TEST(DocTracker, GuidedModeRestartsAndRetriesFailedInitializations) {
  SequenceOptions scene;
  scene.seed = 5;
  scene.foreign_frames = {20, 21, 22, 23, 24};
  const Sequence sequence(scene);
  const TrackedRun run = RunTracker(sequence, DocTrackerOptions());
  EXPECT_EQ(run.num_fragments, 2);
  EXPECT_EQ(run.ended, (std::vector<int>{0, 1}));
  EXPECT_EQ(run.results[23].ended_fragment, 0);
  EXPECT_FALSE(run.results[25].tracked);
  ASSERT_TRUE(run.results[27].new_fragment);
  std::vector<uint64_t> created;
  for (const auto& keyframe : run.results[27].new_keyframes) {
    created.push_back(keyframe->frame_index());
  }
  EXPECT_EQ(created, (std::vector<uint64_t>{26, 27, 25}));
  EXPECT_EQ(Untracked(run, 0, 39), (std::vector<int>{20, 21, 22, 23, 24}));
  for (const auto& [index, fragment] : run.fragment_of) {
    EXPECT_EQ(fragment, index < 20 ? 0 : 1) << "frame " << index;
  }
  for (int fragment = 0; fragment < 2; ++fragment) {
    const FragmentErrors errors = Evaluate(sequence, run, fragment);
    Print(fragment == 0 ? "guided, before the restart"
                        : "guided, after the restart",
          errors);
    ExpectAccurate(errors, 0.05);
  }
}

TEST(DocTracker, FinishEndsTheActiveFragment) {
  SequenceOptions scene;
  scene.num_frames = 8;
  scene.seed = 4;
  const Sequence sequence(scene);
  const TrajectoryPrior prior(&sequence.trajectory(), sequence.cam0_from_cam2(),
                              sequence.prior_offset_ns());
  Map map;
  LocalMapper mapper(DefaultDocumentationMapperOptions().mapping, &map);
  DocTracker tracker(DocTrackerOptions(), &map, &prior, &sequence.vocabulary(),
                     &mapper);
  EXPECT_EQ(tracker.Finish(), -1);  // Nothing to end yet.
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(tracker.Track(sequence.frame(k)).tracked, k > 0);
    mapper.ProcessQueued();
  }
  EXPECT_EQ(tracker.Finish(), 0);
  EXPECT_EQ(tracker.Finish(), -1);
  EXPECT_EQ(tracker.num_fragments(), 1);
  // The next frames start a new fragment in a new sub-map.
  EXPECT_FALSE(tracker.Track(sequence.frame(5)).tracked);
  mapper.ProcessQueued();
  const DocTrackResult result = tracker.Track(sequence.frame(6));
  mapper.ProcessQueued();
  EXPECT_TRUE(result.tracked);
  EXPECT_TRUE(result.new_fragment);
  EXPECT_EQ(result.fragment_id, 1);
  EXPECT_EQ(result.ended_fragment, -1);  // Already ended by Finish().
  EXPECT_EQ(tracker.num_fragments(), 2);
  EXPECT_NE(tracker.SubMapOf(1), tracker.SubMapOf(0));
  EXPECT_EQ(tracker.Finish(), 1);
}

TEST(DocTracker, OptionsCheckRejectsBadValues) {
  const std::vector<std::function<void(DocTrackerOptions*)>> changes = {
      [](DocTrackerOptions* o) { o->max_failed_frames = 0; },
      [](DocTrackerOptions* o) { o->min_init_matches = 7; },
      [](DocTrackerOptions* o) { o->min_init_points = 5; },
      [](DocTrackerOptions* o) { o->min_init_parallax_deg = -1; },
      [](DocTrackerOptions* o) { o->init_window_fraction = 0; },
      [](DocTrackerOptions* o) { o->init_window_fraction = 1.5; },
      [](DocTrackerOptions* o) { o->init_min_depth_m = 0; },
      [](DocTrackerOptions* o) { o->init_max_depth_m = 0.1; },
      [](DocTrackerOptions* o) { o->init_epipolar_band_px = 0; },
      [](DocTrackerOptions* o) { o->max_init_attempts = 0; },
      [](DocTrackerOptions* o) { o->search_radius_px = -1; },
      [](DocTrackerOptions* o) { o->min_projection_matches = 0; },
      [](DocTrackerOptions* o) { o->min_initial_inliers = 0; },
      [](DocTrackerOptions* o) { o->min_local_map_inliers = 0; },
      [](DocTrackerOptions* o) { o->local_map_nn_ratio = 0; },
      [](DocTrackerOptions* o) { o->local_map_nn_ratio = 1.1f; },
      [](DocTrackerOptions* o) { o->local_map_radius_factor = 0; },
      [](DocTrackerOptions* o) { o->recovery_radius_factor = -1; },
      [](DocTrackerOptions* o) { o->max_local_keyframes = 0; },
      [](DocTrackerOptions* o) { o->max_pending_frames = -1; },
      [](DocTrackerOptions* o) { o->two_view.max_iterations = 0; },
  };
  SequenceOptions scene;
  scene.num_frames = 1;
  const Sequence sequence(scene);
  const TrajectoryPrior prior(&sequence.trajectory(), sequence.cam0_from_cam2(),
                              0);
  Map map;
  LocalMapper mapper(LocalMapperOptions(), &map);
  const Vocabulary& vocabulary = sequence.vocabulary();
  for (size_t c = 0; c < changes.size(); ++c) {
    SCOPED_TRACE(c);
    DocTrackerOptions options;
    changes[c](&options);
    EXPECT_THROW(options.Check(), Error);
    EXPECT_THROW(DocTracker(options, &map, &prior, &vocabulary, &mapper),
                 Error);
  }
  const DocTrackerOptions good;
  EXPECT_NO_THROW(good.Check());
  EXPECT_THROW(DocTracker(good, nullptr, &prior, &vocabulary, &mapper), Error);
  EXPECT_THROW(DocTracker(good, &map, nullptr, &vocabulary, &mapper), Error);
  EXPECT_THROW(DocTracker(good, &map, &prior, nullptr, &mapper), Error);
  EXPECT_THROW(DocTracker(good, &map, &prior, &vocabulary, nullptr), Error);
  // Paper mode always ends a fragment at the first failure, whatever
  // max_failed_frames says.
  DocTrackerOptions paper;
  paper.trajectory_guided = false;
  paper.max_failed_frames = 0;
  EXPECT_NO_THROW(DocTracker(paper, &map, &prior, &vocabulary, &mapper));
}

}  // namespace
}  // namespace dcslam
