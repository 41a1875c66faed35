// The per-frame tracking steps of Tracker (see tracker.h).
#include "slam_frontend/localization/local_map_tracking.h"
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
  OptimizeFramePose(options_.pose_optimizer, &current_);
  return DiscardOutlierMatches(&current_) >= options_.min_initial_inliers;
}

bool Tracker::TrackReferenceKeyframe() {
  if (!last_.has_pose) return false;
  ComputeBow(*vocabulary_, current_.features.get());
  current_.ResetMatches();
  const int matches = matcher_.SearchByBow(
      *reference_keyframe_, options_.reference_nn_ratio, &current_);
  if (matches < options_.min_reference_matches) return false;
  current_.cam_from_world = last_.cam_from_world;
  current_.has_pose = true;
  OptimizeFramePose(options_.pose_optimizer, &current_);
  return DiscardOutlierMatches(&current_) >= options_.min_initial_inliers;
}

bool Tracker::TrackLocalMap() {
  UpdateLocalMap();
  SearchLocalLandmarks(matcher_, local_landmarks_,
                       static_cast<float>(options_.local_map_radius_factor),
                       options_.local_map_nn_ratio, &current_);
  OptimizeFramePose(options_.pose_optimizer, &current_);
  num_inliers_ = KeepLocalMapInliers(&current_);
  return num_inliers_ >= options_.min_local_map_inliers;
}

void Tracker::UpdateLocalMap() {
  LocalMap local =
      CollectLocalMap(*map_, current_, map_->FrameGroup(submap_id_),
                      options_.max_local_keyframes);
  if (local.reference != nullptr) reference_keyframe_ = local.reference;
  local_keyframes_ = std::move(local.keyframes);
  local_landmarks_ = std::move(local.landmarks);
}

}  // namespace dcslam
