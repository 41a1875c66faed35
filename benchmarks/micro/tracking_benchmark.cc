// The localization tracker's per-frame work (motion model, local map search,
// pose optimization, keyframe decision) on rendered 1280x720 stereo frames:
// each iteration starts a fresh map from frame 0, tracks the middle frames
// untimed and times Track() of the last one.
#include <benchmark/benchmark.h>

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "benchmarks/micro/micro_inputs.h"
#include "colmap_ext/util/check.h"
#include "slam_frontend/bow/vocabulary.h"
#include "slam_frontend/features/orb_extractor.h"
#include "slam_frontend/features/stereo_matcher.h"
#include "slam_frontend/localization/localization_mapper.h"
#include "slam_frontend/localization/tracker.h"
#include "slam_frontend/localization/vocabulary_training.h"
#include "slam_frontend/map/map.h"

namespace dcslam {
namespace {

// Local mapping is not part of tracking: keyframes are dropped, and the
// mapper always looks idle so keyframe decisions are not deferred.
class DiscardingSink : public KeyframeSink {
 public:
  void InsertKeyframe(std::shared_ptr<Keyframe> keyframe) override {}
  bool IsIdle() const override { return true; }
  int NumQueued() const override { return 0; }
  void InterruptBundleAdjustment() override {}
};

// Features and stereo matches of every frame, extracted once; frames are
// rebuilt from them for each run because tracking mutates them.
struct TrackingInputs {
  LocalizationMapperOptions options;
  std::shared_ptr<const SlamCamera> camera;
  Vocabulary vocabulary;
  std::vector<int64_t> timestamps_ns;
  std::vector<OrbFeatures> left;
  std::vector<StereoMatches> stereo;

  SlamFrame MakeFrame(size_t k) const {
    SlamFrame frame;
    frame.index = k;
    frame.timestamp_ns = timestamps_ns[k];
    frame.camera = camera;
    frame.features =
        MakeFrameFeatures(*camera, left[k], stereo[k].u_right, stereo[k].depth);
    frame.ResetMatches();
    return frame;
  }
};

TrackingInputs MakeTrackingInputs(MicroInputs* inputs) {
  const SurveyRig& rig = inputs->rig();
  const StereoSequence& sequence = inputs->Stereo();
  DCSLAM_CHECK(sequence.left.size() >= 2,
               "tracking benchmark: needs >= 2 stereo frames, got "
                   << sequence.left.size());
  TrackingInputs t{LocalizationMapperOptions(),
                   nullptr,
                   Vocabulary::Load(DefaultVocabularyPath()),
                   {},
                   {},
                   {}};
  t.options.deterministic = true;
  ResolveForCamera(rig.options.loc_width, rig.options.loc_height,
                   rig.options.loc_rate_hz, &t.options);
  t.camera =
      MakeSlamCamera(rig.loc_camera, rig.cam0_from_cam1, t.options.extractor,
                     t.options.close_depth_baselines);
  const OrbExtractor extractor(t.options.extractor);
  t.timestamps_ns = sequence.timestamps_ns;
  for (size_t k = 0; k < sequence.left.size(); ++k) {
    t.left.push_back(extractor.Extract(sequence.left[k]));
    t.stereo.push_back(MatchStereo(
        t.left.back(), extractor.Extract(sequence.right[k]),
        t.camera->pinhole.fx, t.camera->pinhole.baseline_m, t.options.stereo));
  }
  return t;
}

// One tracking session; members are destroyed tracker first.
struct TrackingSession {
  explicit TrackingSession(const TrackingInputs& inputs)
      : tracker(inputs.options.tracking, &map, &inputs.vocabulary, &sink) {}
  Map map;
  DiscardingSink sink;
  Tracker tracker;
};

void BM_TrackFrame(benchmark::State& state, MicroInputs* inputs) {
  try {
    const TrackingInputs t = MakeTrackingInputs(inputs);
    const size_t last = t.left.size() - 1;
    TrackingResult result;
    size_t landmarks = 0;
    for (auto _ : state) {
      state.PauseTiming();
      auto session = std::make_unique<TrackingSession>(t);
      for (size_t k = 0; k < last; ++k) session->tracker.Track(t.MakeFrame(k));
      SlamFrame frame = t.MakeFrame(last);
      state.ResumeTiming();
      result = session->tracker.Track(std::move(frame));
      state.PauseTiming();
      landmarks = session->map.NumLandmarks();
      session.reset();
      state.ResumeTiming();
    }
    // Consecutive frames of a textured scene must track with many inliers.
    if (!result.tracked || result.num_inliers < 100) {
      state.SkipWithError(("frame " + std::to_string(last) +
                           (result.tracked ? " tracked" : " lost") + " with " +
                           std::to_string(result.num_inliers) +
                           " inliers: unrealistic tracking input")
                              .c_str());
      return;
    }
    state.counters["inliers"] = result.num_inliers;
    state.counters["features"] =
        static_cast<double>(t.left[last].keypoints.size());
    state.counters["map_landmarks"] = static_cast<double>(landmarks);
    state.counters["new_keyframe"] = result.new_keyframe;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

}  // namespace

void RegisterTrackingBenchmarks(MicroInputs* inputs) {
  benchmark::RegisterBenchmark("BM_TrackFrame/stereo_1280x720", BM_TrackFrame,
                               inputs)
      ->Unit(benchmark::kMillisecond);
}

}  // namespace dcslam
