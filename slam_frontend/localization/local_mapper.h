// Local mapping (ORB-SLAM2's LocalMapping): for each new keyframe, register
// its observations, cull young landmarks, triangulate new ones with its
// covisible keyframes, fuse duplicates, run a local bundle adjustment and
// cull redundant keyframes. Runs in its own thread (Run) or synchronously
// (ProcessQueued) for the deterministic mode.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <list>
#include <mutex>

#include "slam_frontend/localization/stage_timer.h"
#include "slam_frontend/localization/tracker.h"
#include "slam_frontend/optimization/bundle_adjuster.h"

namespace dcslam {

struct LocalMapperOptions {
  int num_triangulation_neighbors = 10;
  int num_fusion_neighbors = 10;
  int num_second_fusion_neighbors = 5;
  float fuse_radius = 3.0f;
  // Rays closer than this (cosine) are not triangulated from two views.
  double max_cos_parallax = 0.9998;
  // A keyframe whose close landmarks are >= this fraction seen by 3 other
  // keyframes at the same or finer scale is culled.
  double redundant_fraction = 0.9;
  // Landmarks are culled when found in fewer than this fraction of the
  // frames that should have seen them.
  double min_found_ratio = 0.25;
  // A young landmark with at most this many observations two keyframes
  // after its creation is culled (stereo observations count twice):
  // ORB-SLAM2 uses 3 for stereo, 2 for monocular maps.
  int min_young_observations = 3;
  bool local_bundle_adjustment = true;
  bool cull_keyframes = true;
  BundleAdjusterOptions bundle_adjuster;
  MatcherOptions matcher;
  void Check() const;
};

struct LocalMapperStats {
  int num_keyframes = 0;
  int num_triangulated = 0;
  int num_fused = 0;
  int num_culled_keyframes = 0;
  int num_culled_landmarks = 0;
  int num_bundle_adjustments = 0;
  int num_interrupted_bundle_adjustments = 0;
  Json ToJson() const;  // For run reports.
};

class LocalMapper : public KeyframeSink {
 public:
  LocalMapper(const LocalMapperOptions& options, Map* map);

  // Called with each keyframe once mapped (loop closing's queue), and when
  // a keyframe is culled (to drop it from the place-recognition index).
  void SetCallbacks(std::function<void(std::shared_ptr<Keyframe>)> on_mapped,
                    std::function<void(uint64_t keyframe_id)> on_culled);

  // KeyframeSink (called by tracking).
  void InsertKeyframe(std::shared_ptr<Keyframe> keyframe) override;
  bool IsIdle() const override;
  int NumQueued() const override;
  void InterruptBundleAdjustment() override { interrupt_ba_ = true; }

  // Thread body: processes keyframes until Finish() and an empty queue.
  void Run();
  void Finish();
  // Synchronous mode: processes everything queued, then returns.
  void ProcessQueued();
  // Blocks until the queue is empty and nothing is being processed.
  void WaitUntilIdle();

  const LocalMapperStats& stats() const { return stats_; }
  const StageTimer& timer() const { return timer_; }

 private:
  void ProcessKeyframe(const std::shared_ptr<Keyframe>& keyframe);
  bool HasQueued() const;
  // Steps; the caller holds the map mutex unless noted.
  void RegisterKeyframe(const std::shared_ptr<Keyframe>& keyframe);
  void CullLandmarks(const Keyframe& keyframe);
  void TriangulateLandmarks(Keyframe* keyframe);
  void FuseWithNeighbors(Keyframe* keyframe);
  void CullKeyframes(Keyframe* keyframe);
  // Takes the map mutex itself and releases it while solving.
  void LocalBundleAdjustment(const std::shared_ptr<Keyframe>& keyframe);

  LocalMapperOptions options_;
  Map* map_;
  Matcher matcher_;
  std::function<void(std::shared_ptr<Keyframe>)> on_mapped_;
  std::function<void(uint64_t)> on_culled_;

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::condition_variable idle_cv_;
  std::deque<std::shared_ptr<Keyframe>> queue_;
  bool busy_ = false;
  bool finish_ = false;
  std::atomic<bool> interrupt_ba_{false};

  // Landmarks created recently, checked by CullLandmarks.
  std::list<std::shared_ptr<Landmark>> recent_landmarks_;
  LocalMapperStats stats_;
  StageTimer timer_;
};

}  // namespace dcslam
