// Monocular tracking of the documentation camera. Each fragment starts
// with a two-view initialization (homography/fundamental selection,
// parallax check) whose baseline is made metric with the localization
// motion between the two images (paper eqs. 1-3). Frames are then tracked
// against the fragment's local map from a predicted pose and every tracked
// frame becomes a keyframe.
//
// Two modes:
// - trajectory-guided (default): the prediction is the trajectory's motion
//   X_l(t_i) * T_dl since the last tracked frame, applied to that frame's
//   estimate (then constant velocity if that fails); the initialization matches
//   along the predicted epipolar lines; a fragment ends only after
//   `max_failed_frames` consecutive failures, and frames after a failure are
//   tracked from the prediction.
// - paper: a constant-velocity prediction, window matching at
//   initialization, and a fragment ends at the first failure.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "slam_frontend/documentation/doc_init_matching.h"
#include "slam_frontend/documentation/trajectory_prior.h"
#include "slam_frontend/localization/tracker.h"
#include "slam_frontend/matching/matcher.h"
#include "slam_frontend/optimization/pose_optimizer.h"
#include "slam_frontend/solvers/two_view.h"

namespace dcslam {

struct DocTrackerOptions {
  bool trajectory_guided = true;
  // Consecutive failed frames that end a fragment (the paper's behaviour
  // is 1; set automatically when !trajectory_guided).
  int max_failed_frames = 4;

  // Initialization.
  int min_init_matches = 80;
  int min_init_points = 60;
  double min_init_parallax_deg = 1.0;
  // Paper mode: matches are searched within this fraction of the long
  // image side around the same position.
  double init_window_fraction = 0.12;
  // Guided mode: scene depth range along the predicted epipolar line, and
  // the band around it (px at level 0, times the level scale).
  double init_min_depth_m = 0.2;
  double init_max_depth_m = 30.0;
  double init_epipolar_band_px = 6.0;
  float init_nn_ratio = 0.8f;
  // Guided mode: motion candidates farther than this from the predicted
  // relative pose are discarded (settles the planar ambiguity).
  double max_init_rotation_error_deg = 5.0;
  double max_init_direction_error_deg = 30.0;
  // The reference frame is replaced after this many failed attempts.
  int max_init_attempts = 3;

  // Tracking; pixel radii at level 0 of full-resolution pixels, 0 = derived
  // from the image size (15 px per 1000 px of the long side, >= 10).
  double search_radius_px = 0;
  int min_projection_matches = 20;
  int min_initial_inliers = 15;
  int min_local_map_inliers = 30;
  float local_map_nn_ratio = 0.8f;
  double local_map_radius_factor = 1.0;
  // After failed frames the local map is searched from the prediction with
  // this radius factor.
  double recovery_radius_factor = 3.0;
  int max_local_keyframes = 40;
  // After failed frames, the fragment is re-entered only with this many
  // times min_local_map_inliers.
  double reentry_inlier_factor = 2.0;
  // Guided mode: untracked frames kept for a retry once the fragment has
  // keyframes on both sides of them (or a new fragment starts next to
  // them); 0 disables.
  int max_pending_frames = 16;

  TwoViewOptions two_view;
  PoseOptimizerOptions pose_optimizer;
  MatcherOptions matcher;
  void Check() const;
};

// What tracking concluded for one frame.
struct DocTrackResult {
  bool tracked = false;
  int fragment_id = -1;
  int num_inliers = 0;
  // Keyframes created by this call, in creation order: the current
  // frame's (at initialization first the reference frame's), then earlier
  // failed frames tracked again.
  std::vector<std::shared_ptr<Keyframe>> new_keyframes;
  // A fragment that ended before this frame (>= 0), with the reason.
  int ended_fragment = -1;
  std::string end_reason;
  std::string failure;  // Why the frame is not tracked.
  // Set when this frame initialized a new fragment, with the predicted
  // baseline (m) that gave it its scale.
  bool new_fragment = false;
  double initial_baseline_m = 0;
};

class DocTracker {
 public:
  // The vocabulary gives keyframes the BoW vectors local mapping's
  // triangulation search needs.
  DocTracker(const DocTrackerOptions& options, Map* map,
             const TrajectoryPrior* prior, const Vocabulary* vocabulary,
             KeyframeSink* sink);

  // Tracks one frame (time order). Takes the map mutex while working.
  DocTrackResult Track(SlamFrame frame);
  // Ends the current fragment (end of the sequence). Returns its id or -1.
  int Finish();

  int fragment_id() const { return fragment_; }
  // Sub-map of the map holding a fragment.
  int SubMapOf(int fragment_id) const { return submap_of_[fragment_id]; }
  int num_fragments() const { return static_cast<int>(submap_of_.size()); }

 private:
  bool Initialize(DocTrackResult* result);
  bool RejectInitialization(const std::string& reason, DocTrackResult* result);
  // Returns the reference's and the current frame's keyframes.
  std::vector<std::shared_ptr<Keyframe>> StartFragment(
      SlamFrame* reference, const Rigid3d& world_from_reference,
      const Rigid3d& current_from_reference, const FeatureMatches& matches,
      const TwoViewResult& two_view, double scale);
  bool TrackFrame(std::string* failure);
  bool TrackFrom(const Rigid3d& predicted, std::string* failure);
  bool PredictFromTrajectory(Rigid3d* cam_from_world) const;
  bool PredictFromVelocity(Rigid3d* cam_from_world) const;
  // Matches the neighbourhood of `anchor` from the predicted pose and
  // optimizes; returns the inliers.
  int TrackAround(const Keyframe& anchor, const Rigid3d& predicted);
  // Inlier check, then the local map; sets *failure when false.
  bool FinishTracking(int inliers, std::string* failure);
  bool TrackLocalMap(double radius_factor);
  // Makes `frame` the initialization reference unless the current one has
  // at least 2/3 of its features; true if it did.
  bool ConsiderAsReference(const SlamFrame& frame);
  bool RestartFromFailures(DocTrackResult* result);
  void Remember(const SlamFrame& frame);
  void TrackPending(DocTrackResult* result);
  void EndFragment(const std::string& reason, DocTrackResult* result);
  // `newest`: the frame is the latest tracked one (prediction state).
  std::shared_ptr<Keyframe> AddKeyframe(const SlamFrame& frame, bool newest);
  double ProjectionTh() const;

  DocTrackerOptions options_;
  Map* map_;
  const TrajectoryPrior* prior_;
  const Vocabulary* vocabulary_;
  KeyframeSink* sink_;
  Matcher matcher_;

  bool active_ = false;  // A fragment is being tracked.
  int fragment_ = -1;
  std::vector<int> submap_of_;
  int failed_frames_ = 0;
  int init_attempts_ = 0;
  bool has_init_reference_ = false;
  SlamFrame init_reference_;
  // Untracked frames since the last success (guided mode).
  std::deque<SlamFrame> pending_;

  SlamFrame current_;
  // The fragment's newest keyframe (= last tracked frame); its pose follows
  // local BA.
  std::shared_ptr<Keyframe> last_keyframe_;
  bool last_was_tracked_ = false;
  bool has_velocity_ = false;
  Rigid3d velocity_;  // Per frame: cam_from_last.
  int num_inliers_ = 0;
};

}  // namespace dcslam
