// Loop closing (ORB-SLAM2's LoopClosing for stereo, so rigid SE3): each
// mapped keyframe is queried against a bag-of-words index; candidates
// consistent over consecutive keyframes are verified geometrically (BoW
// matches, 3D-3D RANSAC, pose optimization, projection search). A loop in
// one frame group is corrected by an essential-graph optimization and a
// global BA; a loop into another group (a private sub-map) merges the two
// by the found rigid transform.
#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <set>
#include <unordered_set>

#include "slam_frontend/bow/bow_database.h"
#include "slam_frontend/localization/stage_timer.h"
#include "slam_frontend/map/map.h"
#include "slam_frontend/matching/matcher.h"
#include "slam_frontend/optimization/bundle_adjuster.h"
#include "slam_frontend/optimization/pose_graph.h"
#include "slam_frontend/optimization/pose_optimizer.h"

namespace dcslam {

struct LoopCloserOptions {
  bool enabled = true;
  // Keyframes after a loop before the next detection (ORB-SLAM2: 10).
  int min_keyframes_between_loops = 10;
  // Consecutive keyframes whose candidates must agree.
  int consistency = 3;
  float bow_nn_ratio = 0.75f;
  int min_bow_matches = 20;
  // 3D-3D RANSAC on stereo landmarks: the inlier threshold grows with depth
  // (stereo depth error grows with its square).
  double ransac_error_fraction_of_depth = 0.05;
  int min_ransac_inliers = 20;
  float projection_radius = 10.0f;
  int min_loop_inliers = 40;
  // Repetitive ground (a lawn tile) yields geometrically valid but false
  // loops. Within one frame group a loop may only correct as much drift as
  // the path since the candidate can have accumulated.
  double max_drift_fraction = 0.05;
  double min_drift_allowance_m = 0.1;
  double max_drift_deg_per_m = 1.0;
  double min_drift_allowance_deg = 3.0;
  // A merge with a private sub-map has no such prior, so it needs more
  // evidence.
  int min_merge_inliers = 100;
  // Essential graph: covisibility edges at or above this weight.
  int min_essential_weight = 100;
  PoseGraphOptions pose_graph;
  bool global_bundle_adjustment = true;
  BundleAdjusterOptions global_ba;
  MatcherOptions matcher;
  void Check() const;
};

struct LoopCloserStats {
  int num_queries = 0;
  int num_candidates = 0;
  int num_verified = 0;
  int num_rejected_drift = 0;
  int num_loops_corrected = 0;
  int num_submap_merges = 0;
  int num_global_bundle_adjustments = 0;
};

class LoopCloser {
 public:
  LoopCloser(const LoopCloserOptions& options, Map* map,
             const Vocabulary* vocabulary);

  void InsertKeyframe(std::shared_ptr<Keyframe> keyframe);
  // A culled keyframe leaves the place-recognition index.
  void EraseKeyframe(uint64_t keyframe_id) { database_.Erase(keyframe_id); }

  void Run();
  void Finish();
  void ProcessQueued();
  // A global BA of every frame group, once the run is over.
  void FinalBundleAdjustment();

  const LoopCloserStats& stats() const { return stats_; }
  const StageTimer& timer() const { return timer_; }

 private:
  struct Candidate {
    std::shared_ptr<Keyframe> keyframe;
    Rigid3d cam_from_world;  // Of the query keyframe, in the candidate's.
    std::vector<std::shared_ptr<Landmark>> matches;  // Per query feature.
    // Landmarks of the candidate and its covisibles (projection search).
    std::vector<std::shared_ptr<Landmark>> neighborhood_landmarks;
    int num_inliers = 0;
  };
  // A group of keyframes that has been a candidate for `count` queries.
  struct ConsistentGroup {
    std::set<uint64_t> keyframes;
    int count = 0;
  };

  void Process(const std::shared_ptr<Keyframe>& keyframe);
  std::vector<std::shared_ptr<Keyframe>> DetectCandidates(
      const std::shared_ptr<Keyframe>& keyframe);
  bool Verify(const std::shared_ptr<Keyframe>& keyframe,
              const std::shared_ptr<Keyframe>& candidate, Candidate* result);
  // Whether the correction a same-group loop implies is plausible drift.
  bool IsPlausibleDrift(const Keyframe& keyframe, const Keyframe& candidate,
                        const Rigid3d& corrected_cam_from_world) const;
  void CorrectLoop(const std::shared_ptr<Keyframe>& keyframe,
                   const Candidate& loop);
  void MergeGroups(const std::shared_ptr<Keyframe>& keyframe,
                   const Candidate& loop);
  void FuseLoopLandmarks(const std::vector<Keyframe*>& keyframes,
                         const std::map<uint64_t, Rigid3d>& corrected,
                         const Candidate& loop);
  // `corrected_by`: landmark id -> keyframe whose correction moved it.
  void OptimizeEssentialGraph(
      int frame_group, Keyframe* fixed,
      const std::map<uint64_t, Rigid3d>& original,
      const std::map<uint64_t, std::set<uint64_t>>& new_links,
      const std::map<uint64_t, uint64_t>& corrected_by);
  void GlobalBundleAdjustment(int frame_group);

  LoopCloserOptions options_;
  Map* map_;
  const Vocabulary* vocabulary_;
  Matcher matcher_;
  BowDatabase database_;

  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<std::shared_ptr<Keyframe>> queue_;
  bool finish_ = false;

  std::vector<ConsistentGroup> consistent_groups_;
  uint64_t last_loop_keyframe_id_ = 0;
  LoopCloserStats stats_;
  StageTimer timer_;
};

}  // namespace dcslam
