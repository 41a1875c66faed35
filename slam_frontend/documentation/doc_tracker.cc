#include "slam_frontend/documentation/doc_tracker.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <sstream>

#include "colmap_ext/util/check.h"
#include "slam_frontend/documentation/doc_init_matching.h"
#include "slam_frontend/localization/local_map_tracking.h"

namespace dcslam {
namespace {

std::vector<std::shared_ptr<Landmark>> KeyframeLandmarks(
    const Keyframe& keyframe) {
  std::vector<std::shared_ptr<Landmark>> landmarks;
  for (const auto& landmark : keyframe.landmarks()) {
    if (landmark != nullptr && !landmark->bad) landmarks.push_back(landmark);
  }
  return landmarks;
}

}  // namespace

void DocTrackerOptions::Check() const {
  DCSLAM_CHECK(max_failed_frames >= 1,
               "DocTracking.max_failed_frames must be >= 1");
  DCSLAM_CHECK(min_init_matches >= 8 && min_init_points >= 8,
               "DocTracking: initialization needs >= 8 matches and points");
  DCSLAM_CHECK(min_init_parallax_deg >= 0,
               "DocTracking.min_init_parallax_deg must be >= 0");
  DCSLAM_CHECK(init_window_fraction > 0 && init_window_fraction <= 1,
               "DocTracking.init_window_fraction must be in (0, 1]");
  DCSLAM_CHECK(init_min_depth_m > 0 && init_max_depth_m > init_min_depth_m,
               "DocTracking: need 0 < init_min_depth_m < init_max_depth_m");
  DCSLAM_CHECK(init_epipolar_band_px > 0,
               "DocTracking.init_epipolar_band_px must be > 0");
  DCSLAM_CHECK(max_init_attempts >= 1,
               "DocTracking.max_init_attempts must be >= 1");
  DCSLAM_CHECK(search_radius_px >= 0,
               "DocTracking.search_radius_px must be >= 0");
  DCSLAM_CHECK(min_projection_matches > 0 && min_initial_inliers > 0 &&
                   min_local_map_inliers > 0,
               "DocTracking: minimum match counts must be > 0");
  DCSLAM_CHECK(local_map_nn_ratio > 0 && local_map_nn_ratio <= 1,
               "DocTracking.local_map_nn_ratio must be in (0, 1]");
  DCSLAM_CHECK(local_map_radius_factor > 0 && recovery_radius_factor > 0,
               "DocTracking: radius factors must be > 0");
  DCSLAM_CHECK(reentry_inlier_factor >= 1,
               "DocTracking.reentry_inlier_factor must be >= 1");
  DCSLAM_CHECK(max_pending_frames >= 0,
               "DocTracking.max_pending_frames must be >= 0");
  DCSLAM_CHECK(max_local_keyframes > 0,
               "DocTracking.max_local_keyframes must be > 0");
  two_view.Check();
  pose_optimizer.Check();
  matcher.Check();
}

DocTracker::DocTracker(const DocTrackerOptions& options, Map* map,
                       const TrajectoryPrior* prior,
                       const Vocabulary* vocabulary, KeyframeSink* sink)
    : options_(options),
      map_(map),
      prior_(prior),
      vocabulary_(vocabulary),
      sink_(sink),
      matcher_(options.matcher) {
  if (!options_.trajectory_guided) options_.max_failed_frames = 1;
  options_.Check();
  DCSLAM_CHECK(map_ != nullptr && prior_ != nullptr && vocabulary_ != nullptr &&
                   sink_ != nullptr,
               "DocTracker needs a map, a trajectory prior, a vocabulary and "
               "a sink");
}

double DocTracker::ProjectionTh() const {
  const SlamCamera& camera = *current_.camera;
  const double radius_px =
      options_.search_radius_px > 0
          ? options_.search_radius_px
          : std::max(10.0,
                     15.0 * std::max(camera.width, camera.height) / 1000.0);
  // The matcher's radius is th * 2.5 * scales[level] for frontal views.
  return radius_px / (2.5 * camera.scales[0]);
}

DocTrackResult DocTracker::Track(SlamFrame frame) {
  current_ = std::move(frame);
  current_.ResetMatches();
  current_.has_pose = false;
  DocTrackResult result;
  std::lock_guard<std::mutex> lock(map_->mutex());
  if (current_.size() == 0) {
    result.failure = "no features";
  } else if (active_) {
    if (TrackFrame(&result.failure)) {
      result.tracked = true;
      result.num_inliers = num_inliers_;
      result.new_keyframes.push_back(AddKeyframe(current_, true));
    } else if (options_.trajectory_guided) {
      result.tracked = RestartFromFailures(&result);
    }
  } else {
    result.tracked = Initialize(&result);
  }
  if (result.tracked) {
    result.fragment_id = fragment_;
    TrackPending(&result);
    return result;
  }
  if (current_.size() > 0) Remember(current_);
  if (active_) {
    last_was_tracked_ = false;
    if (++failed_frames_ >= options_.max_failed_frames) {
      std::ostringstream reason;
      reason << "tracking failed in " << failed_frames_
             << " consecutive image(s) (" << result.failure << ")";
      const bool had_reference = has_init_reference_;
      EndFragment(reason.str(), &result);
      // The failed images may still start the next fragment.
      has_init_reference_ = had_reference;
      if (current_.size() > 0) ConsiderAsReference(current_);
    }
  }
  return result;
}

bool DocTracker::ConsiderAsReference(const SlamFrame& frame) {
  if (has_init_reference_ && init_reference_.size() * 3 >= frame.size() * 2) {
    return false;
  }
  init_reference_ = frame;
  has_init_reference_ = true;
  init_attempts_ = 0;
  return true;
}

// While the fragment is failing (fewer than max_failed_frames), the failed
// images may already start the next fragment: then the current one ends
// early instead of losing the images until the limit. The reference is the
// failed image with the most features (a dimmed image makes a poor one).
bool DocTracker::RestartFromFailures(DocTrackResult* result) {
  if (ConsiderAsReference(current_)) return false;
  const std::string tracking_failure = result->failure;
  if (Initialize(result)) return true;
  result->failure = tracking_failure;
  return false;
}

void DocTracker::Remember(const SlamFrame& frame) {
  if (!options_.trajectory_guided || options_.max_pending_frames == 0) return;
  pending_.push_back(frame);
  if (pending_.size() > static_cast<size_t>(options_.max_pending_frames)) {
    pending_.pop_front();
  }
}

// Frames that failed since the last success are retried against the
// fragment now that it has keyframes next to them: from the trajectory's
// motion relative to the nearest keyframe in time, nearest first.
void DocTracker::TrackPending(DocTrackResult* result) {
  std::vector<SlamFrame> pending(pending_.begin(), pending_.end());
  pending_.clear();
  std::map<uint64_t, std::shared_ptr<Keyframe>> anchors;
  for (const auto& keyframe : result->new_keyframes) {
    anchors[keyframe->frame_index()] = keyframe;
  }
  auto nearest = [&](uint64_t index) {
    auto it = anchors.lower_bound(index);
    if (it == anchors.end()) return std::prev(it)->second;
    if (it == anchors.begin() || it->first == index) return it->second;
    const auto before = std::prev(it);
    return index - before->first <= it->first - index ? before->second
                                                      : it->second;
  };
  auto gap = [&](const SlamFrame& f) {
    const uint64_t a = nearest(f.index)->frame_index();
    return a > f.index ? a - f.index : f.index - a;
  };
  std::stable_sort(
      pending.begin(), pending.end(),
      [&](const SlamFrame& a, const SlamFrame& b) { return gap(a) < gap(b); });
  for (SlamFrame& frame : pending) {
    if (anchors.count(frame.index)) continue;  // Became a keyframe.
    const std::shared_ptr<Keyframe> anchor = nearest(frame.index);
    current_ = std::move(frame);
    current_.ResetMatches();
    Rigid3d world_from_anchor, current_from_world;
    if (!prior_->WorldFromDoc(anchor->timestamp_ns(), &world_from_anchor) ||
        !prior_->DocFromWorld(current_.timestamp_ns, &current_from_world)) {
      continue;
    }
    const Rigid3d predicted =
        current_from_world * world_from_anchor * anchor->cam_from_world;
    std::string failure;
    if (!FinishTracking(TrackAround(*anchor, predicted), &failure)) continue;
    std::shared_ptr<Keyframe> keyframe = AddKeyframe(current_, false);
    anchors[keyframe->frame_index()] = keyframe;
    result->new_keyframes.push_back(keyframe);
  }
}

int DocTracker::Finish() {
  std::lock_guard<std::mutex> lock(map_->mutex());
  if (!active_) return -1;
  DocTrackResult ignored;
  EndFragment("end of the sequence", &ignored);
  return ignored.ended_fragment;
}

void DocTracker::EndFragment(const std::string& reason,
                             DocTrackResult* result) {
  result->ended_fragment = fragment_;
  result->end_reason = reason;
  active_ = false;
  last_was_tracked_ = false;
  has_velocity_ = false;
  failed_frames_ = 0;
  init_attempts_ = 0;
  has_init_reference_ = false;
  last_keyframe_.reset();
}

std::shared_ptr<Keyframe> DocTracker::AddKeyframe(const SlamFrame& frame,
                                                  bool newest) {
  ComputeBow(*vocabulary_, frame.features.get());
  std::shared_ptr<Keyframe> keyframe =
      map_->AddKeyframe(frame, submap_of_[fragment_]);
  sink_->InsertKeyframe(keyframe);
  if (!newest) return keyframe;
  if (last_keyframe_ != nullptr &&
      frame.index > last_keyframe_->frame_index()) {
    // Per-frame constant velocity (paper mode and fallback prediction).
    const uint64_t gap = frame.index - last_keyframe_->frame_index();
    if (gap == 1) {
      velocity_ =
          frame.cam_from_world * last_keyframe_->cam_from_world.Inverse();
      has_velocity_ = true;
    }
  }
  last_keyframe_ = keyframe;
  last_was_tracked_ = true;
  failed_frames_ = 0;
  return keyframe;
}

// The trajectory's motion since the last tracked image, applied to its
// estimate; false without a trajectory pose at either time.
bool DocTracker::PredictFromTrajectory(Rigid3d* cam_from_world) const {
  Rigid3d world_from_last, cur_from_world_prior;
  if (!prior_->WorldFromDoc(last_keyframe_->timestamp_ns(), &world_from_last) ||
      !prior_->DocFromWorld(current_.timestamp_ns, &cur_from_world_prior)) {
    return false;
  }
  *cam_from_world =
      cur_from_world_prior * world_from_last * last_keyframe_->cam_from_world;
  return true;
}

// Constant velocity per image since the last tracked one; false without a
// velocity.
bool DocTracker::PredictFromVelocity(Rigid3d* cam_from_world) const {
  if (!has_velocity_) return false;
  Rigid3d pose = last_keyframe_->cam_from_world;
  for (uint64_t k = last_keyframe_->frame_index(); k < current_.index; ++k) {
    pose = velocity_ * pose;
  }
  *cam_from_world = pose;
  return true;
}

// Guided mode tracks from both the trajectory's prediction and constant
// velocity and keeps the result with more inliers: with a clock offset off
// by a few tenths of a second the trajectory mispredicts turns, which the
// images' own motion still follows, and on repetitive ground a poor
// prediction can lock onto a shifted copy of the texture with fewer
// inliers than the true pose.
bool DocTracker::TrackFrame(std::string* failure) {
  std::vector<Rigid3d> predictions;
  Rigid3d predicted;
  if (options_.trajectory_guided && PredictFromTrajectory(&predicted)) {
    predictions.push_back(predicted);
  }
  if (PredictFromVelocity(&predicted)) predictions.push_back(predicted);
  if (predictions.empty()) {
    predictions.push_back(last_keyframe_->cam_from_world);
  }
  SlamFrame best;
  int best_inliers = -1;
  for (const Rigid3d& prediction : predictions) {
    current_.ResetMatches();
    if (TrackFrom(prediction, failure) && num_inliers_ > best_inliers) {
      best_inliers = num_inliers_;
      best = current_;
    }
  }
  if (best_inliers < 0) return false;
  // Across a gap only few old landmarks overlap the new view, and a pose
  // resting on them passes its error (scale above all) to everything
  // triangulated next: re-entering the fragment takes stronger evidence,
  // else the next fragment starts.
  if (failed_frames_ > 0 && best_inliers < options_.reentry_inlier_factor *
                                               options_.min_local_map_inliers) {
    *failure = "re-entry after " + std::to_string(failed_frames_) +
               " failed image(s): " + std::to_string(best_inliers) + " inliers";
    return false;
  }
  current_ = std::move(best);
  num_inliers_ = best_inliers;
  return true;
}

bool DocTracker::TrackFrom(const Rigid3d& predicted, std::string* failure) {
  current_.cam_from_world = predicted;
  current_.has_pose = true;
  const double th = ProjectionTh();
  const std::vector<std::shared_ptr<Landmark>> last_landmarks =
      KeyframeLandmarks(*last_keyframe_);
  int inliers = 0;
  if (last_was_tracked_) {
    SearchLocalLandmarks(matcher_, last_landmarks, static_cast<float>(th),
                         options_.local_map_nn_ratio, &current_);
    if (current_.NumTrackedLandmarks() < options_.min_projection_matches) {
      current_.ResetMatches();
      SearchLocalLandmarks(matcher_, last_landmarks, static_cast<float>(2 * th),
                           options_.local_map_nn_ratio, &current_);
    }
    if (current_.NumTrackedLandmarks() >= options_.min_projection_matches) {
      OptimizeFramePose(options_.pose_optimizer, &current_);
      inliers = DiscardOutlierMatches(&current_);
    }
  }
  if (inliers < options_.min_initial_inliers) {
    inliers = TrackAround(*last_keyframe_, predicted);
  }
  return FinishTracking(inliers, failure);
}

int DocTracker::TrackAround(const Keyframe& anchor, const Rigid3d& predicted) {
  current_.cam_from_world = predicted;
  current_.has_pose = true;
  current_.ResetMatches();
  SlamFrame seed;
  seed.landmarks = KeyframeLandmarks(anchor);
  const LocalMap local =
      CollectLocalMap(*map_, seed, map_->FrameGroup(anchor.submap_id()),
                      options_.max_local_keyframes);
  SearchLocalLandmarks(
      matcher_, local.landmarks,
      static_cast<float>(ProjectionTh() * options_.recovery_radius_factor),
      options_.local_map_nn_ratio, &current_);
  OptimizeFramePose(options_.pose_optimizer, &current_);
  return DiscardOutlierMatches(&current_);
}

bool DocTracker::FinishTracking(int inliers, std::string* failure) {
  if (inliers < options_.min_initial_inliers) {
    *failure =
        "pose from the prediction: " + std::to_string(inliers) + " inliers";
    return false;
  }
  if (!TrackLocalMap(options_.local_map_radius_factor)) {
    *failure = "local map: " + std::to_string(num_inliers_) + " inliers";
    return false;
  }
  return true;
}

bool DocTracker::TrackLocalMap(double radius_factor) {
  const LocalMap local =
      CollectLocalMap(*map_, current_, map_->FrameGroup(submap_of_[fragment_]),
                      options_.max_local_keyframes);
  SearchLocalLandmarks(matcher_, local.landmarks,
                       static_cast<float>(radius_factor),
                       options_.local_map_nn_ratio, &current_);
  OptimizeFramePose(options_.pose_optimizer, &current_);
  num_inliers_ = KeepLocalMapInliers(&current_);
  return num_inliers_ >= options_.min_local_map_inliers;
}

}  // namespace dcslam
