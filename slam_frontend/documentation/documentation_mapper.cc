#include "slam_frontend/documentation/documentation_mapper.h"

#include <cmath>
#include <future>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/localization/group_bundle_adjustment.h"
#include "slam_frontend/localization/stage_timer.h"

namespace dcslam {
namespace {

// Keyframes of a fragment in time order.
std::vector<std::shared_ptr<Keyframe>> FragmentKeyframes(const Map& map,
                                                         int submap_id) {
  std::vector<std::shared_ptr<Keyframe>> keyframes;
  for (const auto& keyframe : map.Keyframes()) {
    if (!keyframe->bad && keyframe->submap_id() == submap_id) {
      keyframes.push_back(keyframe);
    }
  }
  std::sort(keyframes.begin(), keyframes.end(),
            [](const auto& a, const auto& b) {
              return a->frame_index() < b->frame_index();
            });
  return keyframes;
}

// Scales a fragment about its first camera centre so its camera path is as
// long as the documentation camera's path predicted from the localization
// trajectory (paper), both measured as chords between the same images so
// sway between images biases neither. Segments without a prediction are
// left out of both sums. Returns the factor applied (1 if unknown).
double RescaleFragment(Map* map, int submap_id, const TrajectoryPrior& prior,
                       double* travelled_m) {
  const auto keyframes = FragmentKeyframes(*map, submap_id);
  *travelled_m = 0;
  double visual = 0;
  for (size_t k = 1; k < keyframes.size(); ++k) {
    Rigid3d world_from_a, world_from_b;
    if (!prior.WorldFromDoc(keyframes[k - 1]->timestamp_ns(), &world_from_a) ||
        !prior.WorldFromDoc(keyframes[k]->timestamp_ns(), &world_from_b)) {
      continue;
    }
    *travelled_m +=
        (world_from_b.translation - world_from_a.translation).norm();
    visual += (keyframes[k]->Center() - keyframes[k - 1]->Center()).norm();
  }
  if (visual <= 0 || *travelled_m <= 0) return 1.0;
  const double scale = *travelled_m / visual;
  const Eigen::Vector3d origin = keyframes.front()->Center();
  for (const auto& keyframe : keyframes) {
    const Eigen::Vector3d center =
        origin + scale * (keyframe->Center() - origin);
    keyframe->cam_from_world.translation =
        -(keyframe->cam_from_world.rotation * center);
  }
  for (const auto& landmark : map->Landmarks()) {
    if (landmark->bad || landmark->submap_id() != submap_id) continue;
    landmark->position = origin + scale * (landmark->position - origin);
    landmark->UpdateNormalAndDepth();
  }
  map->correction_epoch++;  // Work on copies of the old geometry is stale.
  return scale;
}

Json BuildReport(const DocumentationRun& run, const StageTimer& timer,
                 const LocalMapperStats& mapping, double wall_s) {
  Json report = Json::Object();
  int tracked = 0;
  Json untracked = Json::Array();
  for (const DocImageRecord& record : run.images) {
    if (record.tracked) {
      ++tracked;
      continue;
    }
    Json item = Json::Object();
    item["name"] = record.name;
    item["timestamp_ns"] = record.timestamp_ns;
    item["reason"] = record.untracked_reason;
    untracked.push_back(item);
  }
  report["num_images"] = static_cast<int64_t>(run.images.size());
  report["num_tracked"] = tracked;
  report["tracked_fraction"] =
      run.images.empty() ? 0.0
                         : static_cast<double>(tracked) / run.images.size();
  report["num_fragments"] = static_cast<int64_t>(run.fragments.size());
  Json fragments = Json::Array();
  for (const FragmentRecord& f : run.fragments) {
    Json item = Json::Object();
    item["id"] = f.id;
    item["num_images"] = f.num_images;
    item["start_ns"] = f.start_ns;
    item["end_ns"] = f.end_ns;
    item["initial_baseline_m"] = f.initial_baseline_m;
    item["early_scale_correction"] = f.early_scale_correction;
    item["scale_correction"] = f.scale_correction;
    item["travelled_distance_m"] = f.travelled_distance_m;
    item["end_reason"] = f.end_reason;
    fragments.push_back(item);
  }
  report["fragments"] = fragments;
  report["untracked"] = untracked;
  report["local_mapping"] = mapping.ToJson();
  report["num_landmarks"] = static_cast<int64_t>(run.map->NumLandmarks());
  report["timings_ms"] = timer.ToJson();
  report["wall_time_s"] = wall_s;
  report["time_per_image_s"] =
      run.images.empty() ? 0.0 : wall_s / run.images.size();
  Json warnings = Json::Array();
  for (const std::string& w : run.warnings) warnings.push_back(w);
  report["warnings"] = warnings;
  return report;
}

DocumentationRun NewRun() {
  DocumentationRun run;
  run.map = std::make_unique<Map>();
  return run;
}

}  // namespace

void DocumentationMapperOptions::Check() const {
  features.Check();
  tracking.Check();
  mapping.Check();
  DCSLAM_CHECK(early_rescale_distance_m >= 0,
               "Documentation.early_rescale_distance_m must be >= 0");
  DCSLAM_CHECK(min_inlier_fraction >= 0 && min_inlier_fraction < 1,
               "Documentation.min_inlier_fraction must be in [0, 1)");
}

DocTrackerOptions ResolvedTrackerOptions(
    const DocumentationMapperOptions& options) {
  DocTrackerOptions tracking = options.tracking;
  tracking.min_local_map_inliers =
      std::max(tracking.min_local_map_inliers,
               static_cast<int>(
                   std::lround(options.min_inlier_fraction *
                               options.features.extractor.max_num_features)));
  return tracking;
}

DocumentationMapperOptions DefaultDocumentationMapperOptions() {
  DocumentationMapperOptions options;
  // Monocular map (ORB-SLAM2): young landmarks need 2 observations; every
  // documentation image stays a keyframe.
  options.mapping.min_young_observations = 2;
  options.mapping.cull_keyframes = false;
  return options;
}

class DocumentationMapperRun {
 public:
  DocumentationMapperRun(const std::vector<DocImageInput>& images,
                         const Camera& camera, const Trajectory& trajectory,
                         const Rigid3d& cam0_from_cam2, int64_t time_offset_ns,
                         const Vocabulary& vocabulary,
                         const DocumentationMapperOptions& options);
  DocumentationRun Run();

 private:
  void Handle(SlamFrame frame);
  void CloseFragment(int fragment_id, const std::string& reason);
  void EarlyRescale(FragmentRecord& fragment);

  const std::vector<DocImageInput>& images_;
  const DocumentationMapperOptions& options_;
  DocumentationRun run_;
  TrajectoryPrior prior_;
  LocalMapper mapper_;
  DocTracker tracker_;
  StageTimer timer_;
};

DocumentationMapperRun::DocumentationMapperRun(
    const std::vector<DocImageInput>& images, const Camera& camera,
    const Trajectory& trajectory, const Rigid3d& cam0_from_cam2,
    int64_t time_offset_ns, const Vocabulary& vocabulary,
    const DocumentationMapperOptions& options)
    : images_(images),
      options_(options),
      run_(NewRun()),
      prior_(&trajectory, cam0_from_cam2, time_offset_ns),
      mapper_(options.mapping, run_.map.get()),
      tracker_(ResolvedTrackerOptions(options), run_.map.get(), &prior_,
               &vocabulary, &mapper_) {
  run_.camera = MakeDocumentationCamera(camera, options.features);
}

DocumentationRun DocumentationMapperRun::Run() {
  Timer wall;
  const DocFrameBuilder builder(run_.camera, options_.features);
  std::unique_ptr<ProgressReporter> progress;
  if (options_.show_progress) {
    progress = std::make_unique<ProgressReporter>("documentation images",
                                                  images_.size());
  }
  for (size_t i = 0; i < images_.size(); ++i) {
    DocImageRecord record;
    record.index = i;
    record.timestamp_ns = images_[i].timestamp_ns;
    record.name = images_[i].name;
    run_.images.push_back(std::move(record));
  }
  // Features of the next image are extracted while this one is tracked.
  auto build = [&](size_t i, std::vector<std::string>* warnings) {
    Timer timer;
    SlamFrame frame =
        builder.Build(i, images_[i].timestamp_ns, images_[i].path, warnings);
    timer_.Add("features", timer.ElapsedMs());
    return frame;
  };
  std::vector<std::string> next_warnings;
  std::future<SlamFrame> next;
  if (!images_.empty()) {
    next = std::async(std::launch::async, build, 0, &next_warnings);
  }
  for (size_t i = 0; i < images_.size(); ++i) {
    SlamFrame frame = next.get();
    const bool unreadable = !next_warnings.empty();
    run_.warnings.insert(run_.warnings.end(), next_warnings.begin(),
                         next_warnings.end());
    next_warnings.clear();
    if (i + 1 < images_.size()) {
      next = std::async(std::launch::async, build, i + 1, &next_warnings);
    }
    if (unreadable) run_.images[i].untracked_reason = run_.warnings.back();
    Handle(std::move(frame));
    if (progress) progress->Increment();
  }
  const int last = tracker_.Finish();
  if (last >= 0) CloseFragment(last, "end of the sequence");
  if (progress) progress->Finish();
  timer_.Merge(mapper_.timer());
  std::lock_guard<std::mutex> lock(run_.map->mutex());
  run_.report =
      BuildReport(run_, timer_, mapper_.stats(), wall.ElapsedSeconds());
  return std::move(run_);
}

void DocumentationMapperRun::Handle(SlamFrame frame) {
  DocImageRecord& record = run_.images[frame.index];
  record.num_features = static_cast<int>(frame.size());
  record.features = frame.features;
  Timer timer;
  const DocTrackResult result = tracker_.Track(std::move(frame));
  timer_.Add("tracking", timer.ElapsedMs());
  if (result.ended_fragment >= 0) {
    CloseFragment(result.ended_fragment, result.end_reason);
  }
  for (const auto& keyframe : result.new_keyframes) {
    DocImageRecord& tracked = run_.images[keyframe->frame_index()];
    tracked.tracked = true;
    tracked.fragment_id = result.fragment_id;
    tracked.keyframe = keyframe;
    tracked.untracked_reason.clear();
  }
  if (result.tracked) {
    record.num_inliers = result.num_inliers;
    if (result.new_fragment) {
      FragmentRecord fragment;
      fragment.id = result.fragment_id;
      fragment.submap_id = tracker_.SubMapOf(result.fragment_id);
      fragment.initial_baseline_m = result.initial_baseline_m;
      run_.fragments.push_back(fragment);
    }
  } else if (record.untracked_reason.empty()) {
    record.untracked_reason = result.failure;
  }
  mapper_.ProcessQueued();
  if (result.tracked) EarlyRescale(run_.fragments.at(result.fragment_id));
}

// Once a fragment has travelled far enough, its scale is set from that
// whole distance: the initialization's one baseline is often taken while
// the rig accelerates, when a clock offset error skews it most.
void DocumentationMapperRun::EarlyRescale(FragmentRecord& fragment) {
  if (options_.early_rescale_distance_m <= 0 || fragment.early_rescaled) {
    return;
  }
  std::lock_guard<std::mutex> lock(run_.map->mutex());
  const auto keyframes = FragmentKeyframes(*run_.map, fragment.submap_id);
  Rigid3d world_from_first, world_from_last;
  if (keyframes.size() < 3 ||
      !prior_.WorldFromDoc(keyframes.front()->timestamp_ns(),
                           &world_from_first) ||
      !prior_.WorldFromDoc(keyframes.back()->timestamp_ns(),
                           &world_from_last) ||
      (world_from_last.translation - world_from_first.translation).norm() <
          options_.early_rescale_distance_m) {
    return;
  }
  double travelled = 0;
  fragment.early_scale_correction =
      RescaleFragment(run_.map.get(), fragment.submap_id, prior_, &travelled);
  fragment.early_rescaled = true;
}

void DocumentationMapperRun::CloseFragment(int fragment_id,
                                           const std::string& reason) {
  FragmentRecord& fragment = run_.fragments.at(fragment_id);
  fragment.end_reason = reason;
  mapper_.ProcessQueued();  // Synchronous: also a new fragment's keyframes.
  std::lock_guard<std::mutex> lock(run_.map->mutex());
  if (options_.fragment_bundle_adjustment) {
    Timer timer;
    BundleAdjustFrameGroup(run_.map.get(),
                           run_.map->FrameGroup(fragment.submap_id),
                           options_.mapping.bundle_adjuster);
    timer_.Add("fragment_ba", timer.ElapsedMs());
  }
  if (options_.rescale_fragments) {
    fragment.scale_correction =
        RescaleFragment(run_.map.get(), fragment.submap_id, prior_,
                        &fragment.travelled_distance_m);
  }
  const auto keyframes = FragmentKeyframes(*run_.map, fragment.submap_id);
  fragment.num_images = static_cast<int>(keyframes.size());
  if (!keyframes.empty()) {
    fragment.start_ns = keyframes.front()->timestamp_ns();
    fragment.end_ns = keyframes.back()->timestamp_ns();
  }
}

DocumentationRun RunDocumentationMapper(
    const std::vector<DocImageInput>& images, const Camera& camera,
    const Trajectory& trajectory, const Rigid3d& cam0_from_cam2,
    int64_t time_offset_ns, const Vocabulary& vocabulary,
    const DocumentationMapperOptions& options) {
  options.Check();
  DocumentationMapperRun run(images, camera, trajectory, cam0_from_cam2,
                             time_offset_ns, vocabulary, options);
  DocumentationRun result = run.Run();
  result.time_offset_ns = time_offset_ns;
  return result;
}

}  // namespace dcslam
