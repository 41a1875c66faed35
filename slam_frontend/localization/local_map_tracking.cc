#include "slam_frontend/localization/local_map_tracking.h"

#include <map>
#include <unordered_set>

namespace dcslam {

int OptimizeFramePose(const PoseOptimizerOptions& options, SlamFrame* frame) {
  const FrameFeatures& features = *frame->features;
  const SlamCamera& camera = *frame->camera;
  std::vector<Eigen::Vector3d> points;
  std::vector<Observation> observations;
  std::vector<size_t> feature_of;
  for (size_t i = 0; i < frame->size(); ++i) {
    const auto& landmark = frame->landmarks[i];
    if (landmark == nullptr) continue;
    points.push_back(landmark->position);
    observations.push_back(FeatureObservation(camera, features, i));
    feature_of.push_back(i);
  }
  if (observations.size() < 3) {
    for (size_t i = 0; i < frame->size(); ++i) frame->outlier[i] = 1;
    return 0;
  }
  std::vector<char> is_outlier(observations.size(), 0);
  const PoseOptimizerResult result =
      OptimizePose(camera.pinhole, points, observations, options,
                   &frame->cam_from_world, &is_outlier);
  for (size_t k = 0; k < feature_of.size(); ++k) {
    frame->outlier[feature_of[k]] = is_outlier[k];
  }
  return result.num_inliers;
}

namespace {

int DropOutliers(SlamFrame* frame, bool count_found) {
  int inliers = 0;
  for (size_t i = 0; i < frame->size(); ++i) {
    std::shared_ptr<Landmark>& landmark = frame->landmarks[i];
    if (landmark == nullptr) continue;
    if (frame->outlier[i]) {
      landmark.reset();
      frame->outlier[i] = 0;
      continue;
    }
    if (count_found) landmark->num_found++;
    if (landmark->num_observations() > 0) ++inliers;
  }
  return inliers;
}

}  // namespace

int DiscardOutlierMatches(SlamFrame* frame) {
  return DropOutliers(frame, false);
}

int KeepLocalMapInliers(SlamFrame* frame) { return DropOutliers(frame, true); }

LocalMap CollectLocalMap(const Map& map, const SlamFrame& frame, int group,
                         int max_keyframes) {
  std::map<uint64_t, std::pair<Keyframe*, int>> counts;
  for (const auto& landmark : frame.landmarks) {
    if (landmark == nullptr || landmark->bad) continue;
    for (const auto& [kf_id, obs] : landmark->observations()) {
      auto& entry = counts[kf_id];
      entry.first = obs.keyframe;
      ++entry.second;
    }
  }
  std::vector<Keyframe*> local;
  std::unordered_set<uint64_t> included;
  auto include = [&](Keyframe* keyframe) {
    if (keyframe == nullptr || keyframe->bad) return false;
    if (map.FrameGroup(keyframe->submap_id()) != group) return false;
    if (!included.insert(keyframe->id()).second) return false;
    local.push_back(keyframe);
    return true;
  };
  Keyframe* best = nullptr;
  int best_count = 0;
  for (const auto& [kf_id, entry] : counts) {
    if (include(entry.first) && entry.second > best_count) {
      best_count = entry.second;
      best = entry.first;
    }
  }
  const size_t direct = local.size();
  for (size_t k = 0; k < direct; ++k) {
    if (local.size() >= static_cast<size_t>(max_keyframes)) break;
    Keyframe* keyframe = local[k];
    for (Keyframe* neighbor : keyframe->BestCovisibles(10)) {
      if (include(neighbor)) break;
    }
    for (const auto& [child_id, child] : keyframe->children()) {
      if (include(child)) break;
    }
    include(keyframe->parent().get());
  }
  LocalMap result;
  if (best != nullptr) result.reference = best->shared_from_this();
  for (Keyframe* keyframe : local) {
    result.keyframes.push_back(keyframe->shared_from_this());
  }
  std::unordered_set<uint64_t> seen;
  for (const auto& keyframe : result.keyframes) {
    for (const auto& landmark : keyframe->landmarks()) {
      if (landmark == nullptr || landmark->bad) continue;
      if (seen.insert(landmark->id()).second) {
        result.landmarks.push_back(landmark);
      }
    }
  }
  return result;
}

void SearchLocalLandmarks(const Matcher& matcher,
                          const std::vector<std::shared_ptr<Landmark>>& local,
                          float radius_factor, float nn_ratio,
                          SlamFrame* frame) {
  std::unordered_set<uint64_t> matched;
  for (const auto& landmark : frame->landmarks) {
    if (landmark == nullptr || landmark->bad) continue;
    landmark->num_visible++;
    matched.insert(landmark->id());
  }
  std::vector<ProjectedLandmark> candidates;
  for (const auto& landmark : local) {
    if (landmark->bad || matched.count(landmark->id())) continue;
    ProjectedLandmark projected;
    if (!ProjectLandmark(*frame->camera, frame->cam_from_world, landmark, 0.5,
                         &projected)) {
      continue;
    }
    landmark->num_visible++;
    candidates.push_back(std::move(projected));
  }
  if (candidates.empty()) return;
  matcher.SearchByProjection(candidates, radius_factor, nn_ratio, frame);
}

}  // namespace dcslam
