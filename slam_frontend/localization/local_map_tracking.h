// Frame-to-map tracking steps shared by the stereo localization tracker and
// the monocular documentation tracker: pose-only optimization of a frame,
// the local map around it (ORB-SLAM2's UpdateLocalKeyFrames/Points) and the
// projection search of that local map. Callers hold the map mutex.
#pragma once

#include <memory>
#include <vector>

#include "slam_frontend/map/map.h"
#include "slam_frontend/matching/matcher.h"
#include "slam_frontend/optimization/pose_optimizer.h"

namespace dcslam {

// Optimizes frame->cam_from_world against its matched landmarks and sets
// frame->outlier. With fewer than 3 matches every match is an outlier and
// the pose is kept. Returns the number of inliers.
int OptimizeFramePose(const PoseOptimizerOptions& options, SlamFrame* frame);

// Drops the matches flagged as outliers (clearing the flags); returns the
// number of matches left to map landmarks (ones with observations).
int DiscardOutlierMatches(SlamFrame* frame);

// Like DiscardOutlierMatches, and counts every kept match as found (for
// landmark culling).
int KeepLocalMapInliers(SlamFrame* frame);

struct LocalMap {
  std::vector<std::shared_ptr<Keyframe>> keyframes;
  std::vector<std::shared_ptr<Landmark>> landmarks;
  // The keyframe sharing most landmarks with the frame (nullptr if none).
  std::shared_ptr<Keyframe> reference;
};

// Keyframes sharing landmarks with the frame, their best covisibles,
// children and parents, restricted to keyframes of frame group `group`,
// and their landmarks.
LocalMap CollectLocalMap(const Map& map, const SlamFrame& frame, int group,
                         int max_keyframes);

// Projects the local landmarks the frame has not matched yet with its
// current pose and matches them (Matcher::SearchByProjection); updates
// the landmarks' visibility counts.
void SearchLocalLandmarks(const Matcher& matcher,
                          const std::vector<std::shared_ptr<Landmark>>& local,
                          float radius_factor, float nn_ratio,
                          SlamFrame* frame);

}  // namespace dcslam
