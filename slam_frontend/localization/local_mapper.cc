#include "slam_frontend/localization/local_mapper.h"

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"

namespace dcslam {

Json LocalMapperStats::ToJson() const {
  Json json = Json::Object();
  json["num_keyframes"] = num_keyframes;
  json["num_triangulated"] = num_triangulated;
  json["num_fused"] = num_fused;
  json["num_culled_keyframes"] = num_culled_keyframes;
  json["num_culled_landmarks"] = num_culled_landmarks;
  json["num_local_bundle_adjustments"] = num_bundle_adjustments;
  json["num_interrupted_bundle_adjustments"] =
      num_interrupted_bundle_adjustments;
  return json;
}

void LocalMapperOptions::Check() const {
  DCSLAM_CHECK(num_triangulation_neighbors > 0 && num_fusion_neighbors > 0 &&
                   num_second_fusion_neighbors >= 0,
               "Mapping: neighbor counts must be positive");
  DCSLAM_CHECK(fuse_radius > 0, "Mapping.fuse_radius must be > 0");
  DCSLAM_CHECK(max_cos_parallax > 0 && max_cos_parallax < 1,
               "Mapping.max_cos_parallax must be in (0, 1)");
  DCSLAM_CHECK(redundant_fraction > 0 && redundant_fraction <= 1,
               "Mapping.redundant_fraction must be in (0, 1]");
  DCSLAM_CHECK(min_found_ratio >= 0 && min_found_ratio < 1,
               "Mapping.min_found_ratio must be in [0, 1)");
  DCSLAM_CHECK(min_young_observations >= 1,
               "Mapping.min_young_observations must be >= 1");
  bundle_adjuster.Check();
  matcher.Check();
}

LocalMapper::LocalMapper(const LocalMapperOptions& options, Map* map)
    : options_(options), map_(map), matcher_(options.matcher) {
  options_.Check();
  DCSLAM_CHECK(map_ != nullptr, "LocalMapper needs a map");
}

void LocalMapper::SetCallbacks(
    std::function<void(std::shared_ptr<Keyframe>)> on_mapped,
    std::function<void(uint64_t)> on_culled) {
  on_mapped_ = std::move(on_mapped);
  on_culled_ = std::move(on_culled);
}

void LocalMapper::InsertKeyframe(std::shared_ptr<Keyframe> keyframe) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back(std::move(keyframe));
  }
  interrupt_ba_ = true;
  queue_cv_.notify_one();
}

bool LocalMapper::IsIdle() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return queue_.empty() && !busy_;
}

int LocalMapper::NumQueued() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return static_cast<int>(queue_.size());
}

bool LocalMapper::HasQueued() const { return NumQueued() > 0; }

void LocalMapper::Run() {
  std::unique_lock<std::mutex> lock(queue_mutex_);
  while (true) {
    queue_cv_.wait(lock, [this] { return !queue_.empty() || finish_; });
    if (queue_.empty()) break;  // Finished and drained.
    std::shared_ptr<Keyframe> keyframe = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    ProcessKeyframe(keyframe);
    lock.lock();
    busy_ = false;
    if (queue_.empty()) idle_cv_.notify_all();
  }
  idle_cv_.notify_all();
}

void LocalMapper::Finish() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    finish_ = true;
  }
  queue_cv_.notify_all();
}

void LocalMapper::ProcessQueued() {
  while (true) {
    std::shared_ptr<Keyframe> keyframe;
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (queue_.empty()) return;
      keyframe = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    ProcessKeyframe(keyframe);
    std::lock_guard<std::mutex> lock(queue_mutex_);
    busy_ = false;
  }
}

void LocalMapper::WaitUntilIdle() {
  std::unique_lock<std::mutex> lock(queue_mutex_);
  idle_cv_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

void LocalMapper::ProcessKeyframe(const std::shared_ptr<Keyframe>& keyframe) {
  Timer total;
  {
    std::lock_guard<std::mutex> lock(map_->mutex());
    if (keyframe->bad) return;
    RegisterKeyframe(keyframe);
    CullLandmarks(*keyframe);
    Timer timer;
    TriangulateLandmarks(keyframe.get());
    timer_.Add("triangulation", timer.ElapsedMs());
  }
  if (!HasQueued()) {
    Timer timer;
    std::lock_guard<std::mutex> lock(map_->mutex());
    FuseWithNeighbors(keyframe.get());
    timer_.Add("fusion", timer.ElapsedMs());
  }
  interrupt_ba_ = false;
  if (!HasQueued()) {
    if (options_.local_bundle_adjustment) {
      Timer timer;
      LocalBundleAdjustment(keyframe);
      timer_.Add("local_ba", timer.ElapsedMs());
    }
    if (options_.cull_keyframes) {
      std::lock_guard<std::mutex> lock(map_->mutex());
      CullKeyframes(keyframe.get());
    }
  }
  stats_.num_keyframes++;
  timer_.Add("local_mapping", total.ElapsedMs());
  if (on_mapped_) on_mapped_(keyframe);
}

// Observations tracking matched but did not record (ORB-SLAM2's
// ProcessNewKeyFrame); landmarks the keyframe created itself are "recent".
void LocalMapper::RegisterKeyframe(const std::shared_ptr<Keyframe>& keyframe) {
  for (size_t i = 0; i < keyframe->size(); ++i) {
    const std::shared_ptr<Landmark> landmark = keyframe->landmark(i);
    if (landmark == nullptr) continue;
    if (landmark->bad) {
      keyframe->EraseLandmark(i);
      continue;
    }
    if (!landmark->IsObservedBy(keyframe.get())) {
      if (landmark->FeatureIn(keyframe.get()) < 0) {
        landmark->AddObservation(keyframe.get(), static_cast<uint32_t>(i));
      }
      landmark->UpdateNormalAndDepth();
      landmark->UpdateDescriptor();
    } else {
      recent_landmarks_.push_back(landmark);
    }
  }
  keyframe->UpdateConnections();
}

void LocalMapper::CullLandmarks(const Keyframe& keyframe) {
  const int min_observations = options_.min_young_observations;
  for (auto it = recent_landmarks_.begin(); it != recent_landmarks_.end();) {
    const std::shared_ptr<Landmark>& landmark = *it;
    const uint64_t age = keyframe.id() - landmark->first_keyframe_id();
    if (landmark->bad) {
      it = recent_landmarks_.erase(it);
    } else if (landmark->FoundRatio() < options_.min_found_ratio ||
               (age >= 2 && landmark->num_observations() <= min_observations)) {
      map_->EraseLandmark(landmark);
      stats_.num_culled_landmarks++;
      it = recent_landmarks_.erase(it);
    } else if (age >= 3) {
      it = recent_landmarks_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace dcslam
