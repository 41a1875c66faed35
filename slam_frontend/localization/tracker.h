// Frame-to-map tracking for the stereo localization camera (ORB-SLAM2's
// Tracking, reorganized): motion model, then reference keyframe, then the
// local map; pose-only optimization in Ceres. On tracking loss there is no
// relocalization: a new sub-map is initialized from stereo right away at
// the constant-velocity pose, and registered with its parent when that
// happens within a set number of frames.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "slam_frontend/bow/vocabulary.h"
#include "slam_frontend/map/map.h"
#include "slam_frontend/matching/matcher.h"
#include "slam_frontend/optimization/pose_optimizer.h"

namespace dcslam {

struct TrackerOptions {
  // Motion-model search radius at level 0 (px); doubled on retry.
  double motion_model_radius_px = 7.0;
  int min_motion_model_matches = 20;
  float reference_nn_ratio = 0.7f;
  int min_reference_matches = 15;
  float local_map_nn_ratio = 0.8f;
  double local_map_radius_factor = 1.0;
  // Success after pose optimization (first estimate / local map).
  int min_initial_inliers = 10;
  int min_local_map_inliers = 30;
  int max_local_keyframes = 80;

  // Stereo (sub-)map initialization.
  int min_initialization_points = 100;
  // Temporary stereo points the last frame contributes to motion-model
  // tracking, and new landmarks a keyframe creates at least.
  int min_close_points = 100;

  // Keyframes (ORB-SLAM2's NeedNewKeyFrame). Frame counts come from the
  // frame rate: at most one second without a keyframe.
  int max_frames_between_keyframes = 30;
  int min_frames_between_keyframes = 0;
  double reference_ratio = 0.75;
  // Close-point criterion as fractions of the feature budget (ORB-SLAM2's
  // 100 tracked / 70 untracked of 1000 features).
  double max_tracked_close_fraction = 0.10;
  double min_untracked_close_fraction = 0.07;
  int feature_budget = 1000;
  int max_queued_keyframes = 3;

  // A new sub-map initialized within this many frames of the loss is
  // registered with its parent (constant velocity over the gap).
  int max_registration_gap_frames = 30;

  PoseOptimizerOptions pose_optimizer;
  MatcherOptions matcher;
  void Check() const;
};

enum class TrackingState { kNotInitialized, kOk, kLost };

// Why keyframes were taken (for the report).
struct KeyframeDecisionStats {
  int interval = 0;       // Longest allowed span without one.
  int weak_tracking = 0;  // Few inliers relative to the reference.
  int close_points = 0;   // Too few close stereo points tracked.
  int refused_busy = 0;   // Wanted, but local mapping was saturated.
};

// What tracking concluded for one frame (one trajectory record).
struct TrackingResult {
  bool tracked = false;
  bool new_submap = false;
  bool new_keyframe = false;
  int submap_id = 0;
  int num_inliers = 0;
  // Valid when tracked: the pose relative to the reference keyframe.
  std::shared_ptr<Keyframe> reference_keyframe;
  Rigid3d cam_from_reference;
};

// The local mapper as the tracker sees it.
class KeyframeSink {
 public:
  virtual ~KeyframeSink() = default;
  virtual void InsertKeyframe(std::shared_ptr<Keyframe> keyframe) = 0;
  virtual bool IsIdle() const = 0;
  virtual int NumQueued() const = 0;
  // Ask a running local BA to stop early (a keyframe is urgent).
  virtual void InterruptBundleAdjustment() = 0;
};

class Tracker {
 public:
  Tracker(const TrackerOptions& options, Map* map, const Vocabulary* vocabulary,
          KeyframeSink* sink);

  // Tracks one frame. Takes the map mutex while it works on the map.
  TrackingResult Track(SlamFrame frame);

  TrackingState state() const { return state_; }
  int current_submap() const { return submap_id_; }
  const KeyframeDecisionStats& keyframe_stats() const {
    return keyframe_stats_;
  }

 private:
  bool InitializeSubMap(SlamFrame* frame, bool first);
  bool TrackWithMotionModel();
  bool TrackReferenceKeyframe();
  bool TrackLocalMap();
  void UpdateLastFrame();
  void UpdateLocalMap();
  bool NeedNewKeyframe();
  void CreateKeyframe();
  void CreateStereoLandmarks(Keyframe* keyframe, int min_points);
  void OnLost();

  TrackerOptions options_;
  Map* map_;
  const Vocabulary* vocabulary_;
  KeyframeSink* sink_;
  Matcher matcher_;

  TrackingState state_ = TrackingState::kNotInitialized;
  int submap_id_ = 0;
  SlamFrame current_;
  SlamFrame last_;
  Rigid3d last_cam_from_reference_;
  bool last_is_keyframe_ = false;
  uint64_t next_temporary_id_ = 0;
  // Landmarks created only to track the next frame (not in the map).
  std::vector<std::shared_ptr<Landmark>> temporary_landmarks_;

  bool has_velocity_ = false;
  Rigid3d velocity_;  // cam_from_last = current.cam_from_world * last^-1.
  // The last tracked frame, for bridging a loss.
  bool has_last_tracked_ = false;
  // Relative to its reference keyframe, so the bridge follows corrections.
  std::shared_ptr<Keyframe> last_tracked_reference_;
  Rigid3d last_tracked_cam_from_reference_;
  uint64_t last_tracked_index_ = 0;
  Rigid3d LastTrackedCamFromWorld() const {
    return last_tracked_cam_from_reference_ *
           last_tracked_reference_->CurrentCamFromWorld();
  }
  uint64_t lost_since_index_ = 0;

  std::shared_ptr<Keyframe> reference_keyframe_;
  std::shared_ptr<Keyframe> last_keyframe_;
  uint64_t last_keyframe_frame_index_ = 0;
  std::vector<std::shared_ptr<Keyframe>> local_keyframes_;
  std::vector<std::shared_ptr<Landmark>> local_landmarks_;
  int num_inliers_ = 0;
  KeyframeDecisionStats keyframe_stats_;
};

}  // namespace dcslam
