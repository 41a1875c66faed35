// RunLocalizationMapper: the frame pipeline and its report.
#include <exception>
#include <thread>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/localization/bounded_queue.h"
#include "slam_frontend/localization/localization_mapper.h"

namespace dcslam {
namespace {

Json SubMapsJson(const Map& map) {
  std::vector<int> keyframes(map.submaps().size(), 0);
  for (const auto& keyframe : map.Keyframes()) {
    keyframes[keyframe->submap_id()]++;
  }
  Json list = Json::Array();
  for (const SubMap& submap : map.submaps()) {
    Json entry = Json::Object();
    entry["id"] = submap.id;
    entry["parent"] = submap.parent_id;
    entry["registered"] = submap.registered;
    entry["merged_into"] = submap.merged_into;
    entry["first_frame"] = static_cast<int64_t>(submap.first_frame_index);
    entry["start_ns"] = submap.start_ns;
    entry["num_keyframes"] = keyframes[submap.id];
    list.push_back(entry);
  }
  return list;
}

Json BuildReport(const LocalizationRun& run, const StageTimer& timer,
                 const LocalMapperStats& mapping, double wall_s) {
  const Map& map = *run.map;
  Json report = Json::Object();
  int tracked = 0;
  for (const FrameRecord& frame : run.frames) tracked += frame.tracked;
  const size_t n = run.frames.size();
  report["num_frames"] = static_cast<int64_t>(n);
  report["num_tracked"] = tracked;
  report["num_lost"] = static_cast<int64_t>(n - tracked);
  report["tracked_fraction"] = n ? static_cast<double>(tracked) / n : 0.0;
  report["num_keyframes"] = static_cast<int64_t>(map.NumKeyframes());
  report["num_keyframes_created"] =
      static_cast<int64_t>(map.NumKeyframesCreated());
  report["num_landmarks"] = static_cast<int64_t>(map.NumLandmarks());
  int registered = 0;
  for (const SubMap& submap : map.submaps()) {
    registered += submap.parent_id >= 0 && submap.registered;
  }
  report["num_submaps"] = static_cast<int64_t>(map.submaps().size());
  report["num_registered_submaps"] = registered;
  report["num_private_submaps"] =
      static_cast<int64_t>(map.submaps().size()) - 1 - registered;
  report["submaps"] = SubMapsJson(map);
  Json spans = Json::Array();
  for (const auto& [start, end] : run.LostSpans()) {
    Json span = Json::Array();
    span.push_back(start * 1e-9);
    span.push_back(end * 1e-9);
    spans.push_back(span);
  }
  report["lost_spans_s"] = spans;
  report["mapping"] = mapping.ToJson();
  report["timings"] = timer.ToJson();
  report["wall_time_s"] = wall_s;
  const double duration_s =
      n > 1
          ? (run.frames.back().timestamp_ns - run.frames.front().timestamp_ns) *
                1e-9
          : 0.0;
  report["sequence_duration_s"] = duration_s;
  report["real_time_factor"] = duration_s > 0 ? wall_s / duration_s : 0.0;
  report["num_warnings"] = static_cast<int64_t>(run.warnings.size());
  return report;
}

}  // namespace

LocalizationRun RunLocalizationMapper(
    const std::vector<StereoImagePair>& pairs,
    std::shared_ptr<const SlamCamera> camera, const Vocabulary& vocabulary,
    const LocalizationMapperOptions& options) {
  options.Check();
  Timer wall;
  LocalizationRun run;
  run.map = std::make_unique<Map>();
  LocalMapper mapper(options.mapping, run.map.get());
  LoopCloser loop(options.loop, run.map.get(), &vocabulary);
  mapper.SetCallbacks(
      [&loop](std::shared_ptr<Keyframe> kf) { loop.InsertKeyframe(kf); },
      [&loop](uint64_t id) { loop.EraseKeyframe(id); });
  Tracker tracker(options.tracking, run.map.get(), &vocabulary, &mapper);
  const FrameBuilder builder(camera, options.extractor, options.stereo,
                             /*parallel_stereo=*/!options.deterministic);
  StageTimer timer;
  std::unique_ptr<ProgressReporter> progress;
  if (options.show_progress) {
    progress =
        std::make_unique<ProgressReporter>("localization frames", pairs.size());
  }

  auto handle = [&](SlamFrame frame) {
    FrameRecord record;
    record.index = frame.index;
    record.timestamp_ns = frame.timestamp_ns;
    record.num_features = static_cast<int>(frame.size());
    for (size_t i = 0; i < frame.size(); ++i) {
      record.num_stereo += frame.features->HasStereo(i);
    }
    Timer tracking;
    const TrackingResult result = tracker.Track(std::move(frame));
    timer.Add("tracking", tracking.ElapsedMs());
    record.tracked = result.tracked;
    record.submap_id = result.submap_id;
    record.reference_keyframe = result.reference_keyframe;
    record.cam_from_reference = result.cam_from_reference;
    record.num_inliers = result.num_inliers;
    run.frames.push_back(std::move(record));
    if (options.deterministic) {
      mapper.ProcessQueued();
      loop.ProcessQueued();
    }
    if (progress) progress->Increment();
  };

  if (options.deterministic) {
    for (size_t i = 0; i < pairs.size(); ++i) {
      handle(builder.Build(i, pairs[i], &run.warnings, &timer));
    }
  } else {
    BoundedQueue<SlamFrame> queue(4);
    std::exception_ptr builder_error;
    std::vector<std::string> builder_warnings;
    std::exception_ptr mapping_error, loop_error;
    std::thread mapping_thread([&] {
      try {
        mapper.Run();
      } catch (...) {
        mapping_error = std::current_exception();
        queue.Close();  // Stop early rather than track to the end.
      }
    });
    std::thread loop_thread([&] {
      try {
        loop.Run();
      } catch (...) {
        loop_error = std::current_exception();
        queue.Close();
      }
    });
    std::thread builder_thread([&] {
      try {
        for (size_t i = 0; i < pairs.size(); ++i) {
          if (!queue.Push(
                  builder.Build(i, pairs[i], &builder_warnings, &timer))) {
            break;
          }
        }
      } catch (...) {
        builder_error = std::current_exception();
      }
      queue.Close();
    });
    std::exception_ptr tracking_error;
    try {
      while (std::optional<SlamFrame> frame = queue.Pop()) {
        handle(std::move(*frame));
      }
    } catch (...) {
      tracking_error = std::current_exception();
      queue.Close();
    }
    builder_thread.join();
    mapper.Finish();
    mapping_thread.join();
    loop.Finish();  // After mapping: it queues keyframes for loop closing.
    loop_thread.join();
    if (builder_error) std::rethrow_exception(builder_error);
    if (mapping_error) std::rethrow_exception(mapping_error);
    if (loop_error) std::rethrow_exception(loop_error);
    if (tracking_error) std::rethrow_exception(tracking_error);
    run.warnings.insert(run.warnings.end(), builder_warnings.begin(),
                        builder_warnings.end());
  }
  if (progress) progress->Finish();
  if (options.final_bundle_adjustment) {
    Timer final_ba;
    loop.FinalBundleAdjustment();
    timer.Add("final_ba", final_ba.ElapsedMs());
  }
  timer.Merge(mapper.timer());
  timer.Merge(loop.timer());
  std::lock_guard<std::mutex> lock(run.map->mutex());
  run.report = BuildReport(run, timer, mapper.stats(), wall.ElapsedSeconds());
  const LoopCloserStats& loops = loop.stats();
  Json loop_json = Json::Object();
  loop_json["num_queries"] = loops.num_queries;
  loop_json["num_candidates"] = loops.num_candidates;
  loop_json["num_verified"] = loops.num_verified;
  loop_json["num_rejected_drift"] = loops.num_rejected_drift;
  loop_json["num_loops_corrected"] = loops.num_loops_corrected;
  loop_json["num_submap_merges"] = loops.num_submap_merges;
  loop_json["num_global_bundle_adjustments"] =
      loops.num_global_bundle_adjustments;
  run.report["loop_closing"] = loop_json;
  const KeyframeDecisionStats& decisions = tracker.keyframe_stats();
  Json decisions_json = Json::Object();
  decisions_json["interval"] = decisions.interval;
  decisions_json["weak_tracking"] = decisions.weak_tracking;
  decisions_json["close_points"] = decisions.close_points;
  decisions_json["refused_busy"] = decisions.refused_busy;
  run.report["keyframe_decisions"] = decisions_json;
  return run;
}

}  // namespace dcslam
