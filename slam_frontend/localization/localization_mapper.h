// The localization SLAM system: frames flow from a builder thread through
// tracking (calling thread) to local mapping (its own thread), and loop
// closing; or all in the calling thread in deterministic mode, which gives
// identical results run to run.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "colmap_ext/geometry/trajectory.h"
#include "colmap_ext/util/json.h"
#include "slam_frontend/localization/frame_builder.h"
#include "slam_frontend/localization/local_mapper.h"
#include "slam_frontend/localization/loop_closer.h"
#include "slam_frontend/localization/tracker.h"

namespace dcslam {

struct LocalizationMapperOptions {
  OrbExtractorOptions extractor;
  StereoMatcherOptions stereo;
  TrackerOptions tracking;
  LocalMapperOptions mapping;
  LoopCloserOptions loop;
  // A global BA of the whole map after the last frame.
  bool final_bundle_adjustment = true;

  // Settings resolved from the image size and frame rate when 0 (see
  // ResolveForCamera), so one set of defaults serves 640x360 at 20 fps and
  // 1280x720 at 60 fps alike.
  int num_features = 0;               // 1000 at 640x360, 2000 at 1280x720.
  double motion_model_radius_px = 0;  // 7 px at 752 px width, linear.
  double keyframe_interval_s = 1.0;   // Longest span without a keyframe.
  double registration_gap_s = 1.0;    // Sub-map registration window.
  // Stereo points closer than this many baselines are "close".
  double close_depth_baselines = 40.0;

  bool deterministic = false;  // Single thread, reproducible.
  bool show_progress = true;
  void Check() const;
};

// Fills the size/rate-dependent fields of the sub-option structs.
void ResolveForCamera(int width, int height, double fps,
                      LocalizationMapperOptions* options);

// The stereo rig as the SLAM needs it; throws dcslam::Error naming the
// problem if the pair is not rectified (same pinhole intrinsics, right
// camera along +x).
std::shared_ptr<const SlamCamera> MakeSlamCamera(
    const Camera& left, const Rigid3d& left_from_right,
    const OrbExtractorOptions& extractor, double close_depth_baselines);

// One frame's outcome, kept current as keyframes move.
struct FrameRecord {
  uint64_t index = 0;
  int64_t timestamp_ns = 0;
  bool tracked = false;
  int submap_id = 0;
  std::shared_ptr<const Keyframe> reference_keyframe;
  Rigid3d cam_from_reference;
  int num_inliers = 0;
  int num_features = 0;
  int num_stereo = 0;

  Rigid3d CamFromWorld() const;
};

struct LocalizationRun {
  std::unique_ptr<Map> map;
  std::vector<FrameRecord> frames;
  std::vector<std::string> warnings;
  Json report;

  // Tracked frames as world_from_cam0 (TUM rows).
  std::vector<TimedPose> TrackedPoses() const;
  // For the documentation stages: a break before every frame that follows
  // a lost span or starts a private sub-map, so nothing is interpolated
  // across them.
  Trajectory ToTrajectory() const;
  // [first_lost_ns, last_lost_ns] of each lost span.
  std::vector<std::pair<int64_t, int64_t>> LostSpans() const;
};

LocalizationRun RunLocalizationMapper(const std::vector<StereoImagePair>& pairs,
                                      std::shared_ptr<const SlamCamera> camera,
                                      const Vocabulary& vocabulary,
                                      const LocalizationMapperOptions& options);

}  // namespace dcslam
