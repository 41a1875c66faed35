// The per-frame tracking steps of Tracker (see tracker.h).
#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "slam_frontend/localization/tracker.h"

namespace dcslam {
namespace {
constexpr uint64_t kTemporaryLandmarkIdBase = uint64_t{1} << 62;
}  // namespace

void Tracker::UpdateLastFrame() {
  if (!last_.has_pose) return;
  // The reference keyframe may have moved since (local BA, loop closing).
  if (last_.reference_keyframe != nullptr) {
    last_.cam_from_world = last_cam_from_reference_ *
                           last_.reference_keyframe->CurrentCamFromWorld();
  }
  // Landmarks fused since are replaced by their survivors.
  for (auto& landmark : last_.landmarks) {
    for (int hops = 0;
         landmark != nullptr && landmark->replaced_by != nullptr && hops < 8;
         ++hops) {
      landmark = landmark->replaced_by;
    }
  }
  if (last_is_keyframe_ || !last_.camera->IsStereo()) return;
  // Temporary landmarks from the last frame's close stereo points make
  // motion-model tracking robust between keyframes (ORB-SLAM2).
  const FrameFeatures& features = *last_.features;
  const double close = last_.camera->close_depth_m;
  int count = 0;
  for (const auto& [depth, i] : StereoFeaturesByDepth(features)) {
    const std::shared_ptr<Landmark>& existing = last_.landmarks[i];
    if (existing == nullptr || existing->num_observations() < 1) {
      auto landmark = std::make_shared<Landmark>(
          kTemporaryLandmarkIdBase + next_temporary_id_++,
          last_.UnprojectStereo(i), nullptr);
      landmark->descriptor = features.descriptors[i];
      last_.landmarks[i] = landmark;
      last_.outlier[i] = 0;
      temporary_landmarks_.push_back(std::move(landmark));
    }
    ++count;
    if (depth > close && count > options_.min_close_points) break;
  }
}

bool Tracker::TrackWithMotionModel() {
  if (!last_.has_pose) return false;
  current_.cam_from_world = velocity_ * last_.cam_from_world;
  current_.has_pose = true;
  current_.ResetMatches();
  const float radius = static_cast<float>(options_.motion_model_radius_px);
  int matches = matcher_.SearchByProjection(last_, radius, &current_);
  if (matches < options_.min_motion_model_matches) {
    current_.ResetMatches();
    matches = matcher_.SearchByProjection(last_, 2.f * radius, &current_);
  }
  if (matches < options_.min_motion_model_matches) return false;
  OptimizeCurrentPose();
  return DiscardOutliers() >= options_.min_initial_inliers;
}

bool Tracker::TrackReferenceKeyframe() {
  if (!last_.has_pose) return false;
  ComputeBow(current_.features.get());
  current_.ResetMatches();
  const int matches = matcher_.SearchByBow(
      *reference_keyframe_, options_.reference_nn_ratio, &current_);
  if (matches < options_.min_reference_matches) return false;
  current_.cam_from_world = last_.cam_from_world;
  current_.has_pose = true;
  OptimizeCurrentPose();
  return DiscardOutliers() >= options_.min_initial_inliers;
}

bool Tracker::TrackLocalMap() {
  UpdateLocalMap();
  SearchLocalLandmarks();
  OptimizeCurrentPose();
  num_inliers_ = 0;
  for (size_t i = 0; i < current_.size(); ++i) {
    std::shared_ptr<Landmark>& landmark = current_.landmarks[i];
    if (landmark == nullptr) continue;
    if (current_.outlier[i]) {
      landmark.reset();
      current_.outlier[i] = 0;
      continue;
    }
    landmark->num_found++;
    if (landmark->num_observations() > 0) ++num_inliers_;
  }
  return num_inliers_ >= options_.min_local_map_inliers;
}

int Tracker::OptimizeCurrentPose() {
  const FrameFeatures& features = *current_.features;
  const SlamCamera& camera = *current_.camera;
  std::vector<Eigen::Vector3d> points;
  std::vector<Observation> observations;
  std::vector<size_t> feature_of;
  for (size_t i = 0; i < current_.size(); ++i) {
    const auto& landmark = current_.landmarks[i];
    if (landmark == nullptr) continue;
    points.push_back(landmark->position);
    observations.push_back(FeatureObservation(camera, features, i));
    feature_of.push_back(i);
  }
  if (observations.size() < 3) {
    for (size_t i = 0; i < current_.size(); ++i) current_.outlier[i] = 1;
    return 0;
  }
  std::vector<char> is_outlier(observations.size(), 0);
  const PoseOptimizerResult result = OptimizePose(
      camera.pinhole, points, observations, options_.pose_optimizer,
      &current_.cam_from_world, &is_outlier);
  for (size_t k = 0; k < feature_of.size(); ++k) {
    current_.outlier[feature_of[k]] = is_outlier[k];
  }
  return result.num_inliers;
}

int Tracker::DiscardOutliers() {
  int inliers = 0;
  for (size_t i = 0; i < current_.size(); ++i) {
    std::shared_ptr<Landmark>& landmark = current_.landmarks[i];
    if (landmark == nullptr) continue;
    if (current_.outlier[i]) {
      landmark.reset();
      current_.outlier[i] = 0;
    } else if (landmark->num_observations() > 0) {
      ++inliers;
    }
  }
  return inliers;
}

// Local keyframes: those sharing landmarks with the frame, their best
// covisibles, children and parents (ORB-SLAM2's UpdateLocalKeyFrames),
// restricted to sub-maps that share the current frame of reference.
void Tracker::UpdateLocalMap() {
  const int group = map_->FrameGroup(submap_id_);
  std::map<uint64_t, std::pair<Keyframe*, int>> counts;
  for (const auto& landmark : current_.landmarks) {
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
    if (map_->FrameGroup(keyframe->submap_id()) != group) return false;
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
    if (local.size() >= static_cast<size_t>(options_.max_local_keyframes)) {
      break;
    }
    Keyframe* keyframe = local[k];
    for (Keyframe* neighbor : keyframe->BestCovisibles(10)) {
      if (include(neighbor)) break;
    }
    for (const auto& [child_id, child] : keyframe->children()) {
      if (include(child)) break;
    }
    include(keyframe->parent().get());
  }
  if (best != nullptr) reference_keyframe_ = best->shared_from_this();

  local_keyframes_.clear();
  for (Keyframe* keyframe : local) {
    local_keyframes_.push_back(keyframe->shared_from_this());
  }
  local_landmarks_.clear();
  std::unordered_set<uint64_t> seen;
  for (const auto& keyframe : local_keyframes_) {
    for (const auto& landmark : keyframe->landmarks()) {
      if (landmark == nullptr || landmark->bad) continue;
      if (seen.insert(landmark->id()).second) {
        local_landmarks_.push_back(landmark);
      }
    }
  }
}

void Tracker::SearchLocalLandmarks() {
  std::unordered_set<uint64_t> matched;
  for (const auto& landmark : current_.landmarks) {
    if (landmark == nullptr || landmark->bad) continue;
    landmark->num_visible++;
    matched.insert(landmark->id());
  }
  std::vector<ProjectedLandmark> candidates;
  for (const auto& landmark : local_landmarks_) {
    if (landmark->bad || matched.count(landmark->id())) continue;
    ProjectedLandmark projected;
    if (!ProjectLandmark(*current_.camera, current_.cam_from_world, landmark,
                         0.5, &projected)) {
      continue;
    }
    landmark->num_visible++;
    candidates.push_back(std::move(projected));
  }
  if (candidates.empty()) return;
  matcher_.SearchByProjection(
      candidates, static_cast<float>(options_.local_map_radius_factor),
      options_.local_map_nn_ratio, &current_);
}

}  // namespace dcslam
