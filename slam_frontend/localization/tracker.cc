#include "slam_frontend/localization/tracker.h"

#include <algorithm>
#include <unordered_set>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

// velocity^k * pose: constant-velocity extrapolation over k frames.
Rigid3d Extrapolate(const Rigid3d& velocity, const Rigid3d& pose, uint64_t k) {
  Rigid3d result = pose;
  for (uint64_t i = 0; i < k; ++i) result = velocity * result;
  return result;
}

}  // namespace

void TrackerOptions::Check() const {
  DCSLAM_CHECK(motion_model_radius_px > 0,
               "Tracking.motion_model_radius_px must be > 0");
  DCSLAM_CHECK(min_motion_model_matches > 0 && min_reference_matches > 0,
               "Tracking: minimum match counts must be > 0");
  DCSLAM_CHECK(min_initial_inliers > 0 && min_local_map_inliers > 0,
               "Tracking: minimum inlier counts must be > 0");
  DCSLAM_CHECK(reference_nn_ratio > 0 && reference_nn_ratio <= 1 &&
                   local_map_nn_ratio > 0 && local_map_nn_ratio <= 1,
               "Tracking: nn ratios must be in (0, 1]");
  DCSLAM_CHECK(max_local_keyframes > 0,
               "Tracking.max_local_keyframes must be > 0");
  DCSLAM_CHECK(min_initialization_points > 0,
               "Tracking.min_initialization_points must be > 0");
  DCSLAM_CHECK(
      max_frames_between_keyframes > 0 && min_frames_between_keyframes >= 0,
      "Tracking: keyframe intervals must be positive");
  DCSLAM_CHECK(reference_ratio > 0 && reference_ratio < 1,
               "Tracking.reference_ratio must be in (0, 1)");
  DCSLAM_CHECK(feature_budget > 0, "Tracking.feature_budget must be > 0");
  DCSLAM_CHECK(max_registration_gap_frames >= 0,
               "Tracking.max_registration_gap_frames must be >= 0");
  pose_optimizer.Check();
  matcher.Check();
}

Tracker::Tracker(const TrackerOptions& options, Map* map,
                 const Vocabulary* vocabulary, KeyframeSink* sink)
    : options_(options),
      map_(map),
      vocabulary_(vocabulary),
      sink_(sink),
      matcher_(options.matcher) {
  options_.Check();
  DCSLAM_CHECK(map_ != nullptr && vocabulary_ != nullptr && sink_ != nullptr,
               "Tracker needs a map, a vocabulary and a keyframe sink");
}

TrackingResult Tracker::Track(SlamFrame frame) {
  current_ = std::move(frame);
  current_.ResetMatches();
  current_.has_pose = false;
  TrackingResult result;
  std::lock_guard<std::mutex> lock(map_->mutex());

  bool ok = false;
  if (state_ == TrackingState::kNotInitialized) {
    ok = InitializeSubMap(&current_, /*first=*/true);
  } else {
    if (state_ == TrackingState::kOk) {
      UpdateLastFrame();
      if (has_velocity_) ok = TrackWithMotionModel();
      if (!ok && reference_keyframe_ != nullptr) ok = TrackReferenceKeyframe();
      if (ok) ok = TrackLocalMap();
      temporary_landmarks_.clear();
      if (!ok) OnLost();
    }
    if (!ok && state_ == TrackingState::kLost) {
      ok = InitializeSubMap(&current_, /*first=*/false);
      result.new_submap = ok;
    } else if (ok) {
      if (last_.has_pose) {
        velocity_ = current_.cam_from_world * last_.cam_from_world.Inverse();
        has_velocity_ = true;
      }
      // Matches to temporary landmarks do not go into keyframes.
      for (auto& landmark : current_.landmarks) {
        if (landmark != nullptr && landmark->num_observations() == 0) {
          landmark.reset();
        }
      }
      last_is_keyframe_ = false;
      if (NeedNewKeyframe()) {
        CreateKeyframe();
        result.new_keyframe = true;
      }
    }
  }

  if (ok) {
    current_.reference_keyframe = reference_keyframe_;
    has_last_tracked_ = true;
    last_tracked_index_ = current_.index;
    result.tracked = true;
    result.reference_keyframe = reference_keyframe_;
    result.cam_from_reference =
        current_.cam_from_world * reference_keyframe_->cam_from_world.Inverse();
    last_tracked_reference_ = reference_keyframe_;
    last_tracked_cam_from_reference_ = result.cam_from_reference;
  }
  result.new_keyframe = result.new_keyframe || result.new_submap;
  result.submap_id = submap_id_;
  result.num_inliers = ok ? num_inliers_ : 0;
  last_ = current_;
  if (ok) last_cam_from_reference_ = result.cam_from_reference;
  if (!ok) last_.has_pose = false;
  return result;
}

bool Tracker::InitializeSubMap(SlamFrame* frame, bool first) {
  const FrameFeatures& features = *frame->features;
  int num_stereo = 0;
  for (size_t i = 0; i < features.size(); ++i) {
    if (features.HasStereo(i)) ++num_stereo;
  }
  if (num_stereo < options_.min_initialization_points) return false;

  bool registered = first;
  frame->cam_from_world = Rigid3d();
  if (!first) {
    const uint64_t gap = frame->index - last_tracked_index_;
    registered =
        has_last_tracked_ &&
        gap <= static_cast<uint64_t>(options_.max_registration_gap_frames + 1);
    if (has_last_tracked_) {
      const Rigid3d last_tracked = LastTrackedCamFromWorld();
      frame->cam_from_world = registered && has_velocity_
                                  ? Extrapolate(velocity_, last_tracked, gap)
                                  : last_tracked;
    }
    const int parent = submap_id_;
    submap_id_ = map_->CreateSubMap(parent, frame->index, frame->timestamp_ns);
    SubMap& submap = map_->submap(submap_id_);
    submap.registered = registered;
    if (last_keyframe_ != nullptr) {
      submap.anchor_keyframe_id = last_keyframe_->id();
      submap.has_anchor = true;
      last_keyframe_->protect_count++;  // Keep the anchor for the BA tie.
    }
    if (!registered) has_velocity_ = false;
  }
  frame->has_pose = true;
  ComputeBow(*vocabulary_, frame->features.get());
  frame->ResetMatches();
  std::shared_ptr<Keyframe> keyframe = map_->AddKeyframe(*frame, submap_id_);
  map_->submap(submap_id_).first_keyframe_id = keyframe->id();
  CreateStereoLandmarks(keyframe.get(), /*min_points=*/1 << 30);
  for (size_t i = 0; i < frame->size(); ++i) {
    frame->landmarks[i] = keyframe->landmark(i);
  }
  state_ = TrackingState::kOk;
  reference_keyframe_ = keyframe;
  last_keyframe_ = keyframe;
  last_keyframe_frame_index_ = frame->index;
  last_is_keyframe_ = true;
  local_keyframes_ = {keyframe};
  num_inliers_ = keyframe->NumTrackedLandmarks(1);
  sink_->InsertKeyframe(keyframe);
  return true;
}

void Tracker::OnLost() {
  state_ = TrackingState::kLost;
  lost_since_index_ = current_.index;
  reference_keyframe_.reset();
  local_keyframes_.clear();
  local_landmarks_.clear();
  current_.has_pose = false;
  current_.ResetMatches();
}

void Tracker::CreateStereoLandmarks(Keyframe* keyframe, int min_points) {
  const double close = keyframe->camera().close_depth_m;
  int count = 0;
  for (const auto& [depth, i] : StereoFeaturesByDepth(keyframe->features())) {
    const std::shared_ptr<Landmark>& existing = keyframe->landmark(i);
    if (existing == nullptr || existing->bad ||
        existing->num_observations() < 1) {
      std::shared_ptr<Landmark> landmark =
          map_->AddLandmark(keyframe->UnprojectStereo(i), keyframe);
      Map::Associate(landmark, keyframe, i);
      landmark->UpdateDescriptor();
      landmark->UpdateNormalAndDepth();
      if (i < current_.landmarks.size()) current_.landmarks[i] = landmark;
    }
    ++count;
    if (depth > close && count > min_points) break;
  }
}

// ORB-SLAM2's NeedNewKeyFrame for stereo, with the close-point counts
// taken relative to the feature budget.
bool Tracker::NeedNewKeyframe() {
  if (reference_keyframe_ == nullptr) return false;
  const uint64_t since = current_.index - last_keyframe_frame_index_;
  const bool idle = sink_->IsIdle();
  const int min_observations = map_->NumKeyframes() <= 2 ? 2 : 3;
  const int reference_matches =
      reference_keyframe_->NumTrackedLandmarks(min_observations);

  const FrameFeatures& features = *current_.features;
  const double close = current_.camera->close_depth_m;
  int tracked_close = 0;
  int untracked_close = 0;
  for (size_t i = 0; i < features.size(); ++i) {
    if (!features.HasStereo(i) || features.depth[i] >= close) continue;
    if (current_.landmarks[i] != nullptr && !current_.outlier[i]) {
      ++tracked_close;
    } else {
      ++untracked_close;
    }
  }
  const double budget = options_.feature_budget;
  const bool need_close =
      tracked_close < options_.max_tracked_close_fraction * budget &&
      untracked_close > options_.min_untracked_close_fraction * budget;
  const double ratio =
      map_->NumKeyframes() < 2 ? 0.4 : options_.reference_ratio;

  const bool c1a =
      since >= static_cast<uint64_t>(options_.max_frames_between_keyframes);
  const bool c1b =
      since >= static_cast<uint64_t>(options_.min_frames_between_keyframes) &&
      idle;
  const bool c1c = num_inliers_ < reference_matches * 0.25 || need_close;
  const bool c2 = (num_inliers_ < reference_matches * ratio || need_close) &&
                  num_inliers_ > 15;
  if (!((c1a || c1b || c1c) && c2)) return false;
  if (!idle) {
    sink_->InterruptBundleAdjustment();
    if (sink_->NumQueued() >= options_.max_queued_keyframes) {
      keyframe_stats_.refused_busy++;
      return false;
    }
  }
  if (c1a) {
    keyframe_stats_.interval++;
  } else if (num_inliers_ < reference_matches * ratio) {
    keyframe_stats_.weak_tracking++;
  } else {
    keyframe_stats_.close_points++;
  }
  return true;
}

void Tracker::CreateKeyframe() {
  ComputeBow(*vocabulary_, current_.features.get());
  std::shared_ptr<Keyframe> keyframe = map_->AddKeyframe(current_, submap_id_);
  CreateStereoLandmarks(keyframe.get(), options_.min_close_points);
  reference_keyframe_ = keyframe;
  last_keyframe_ = keyframe;
  last_keyframe_frame_index_ = current_.index;
  last_is_keyframe_ = true;
  sink_->InsertKeyframe(keyframe);
}

}  // namespace dcslam
