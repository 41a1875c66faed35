// Two-view initialization of a documentation fragment (see doc_tracker.h).
#include <algorithm>
#include <cmath>

#include "slam_frontend/documentation/doc_tracker.h"

namespace dcslam {
bool DocTracker::RejectInitialization(const std::string& reason,
                                      DocTrackResult* result) {
  result->failure = "initialization: " + reason;
  if (++init_attempts_ >= options_.max_init_attempts) {
    init_reference_ = current_;  // Start over from this frame.
    init_attempts_ = 0;
  }
  return false;
}

bool DocTracker::Initialize(DocTrackResult* result) {
  if (!has_init_reference_) {
    init_reference_ = current_;
    has_init_reference_ = true;
    init_attempts_ = 0;
    result->failure = "initialization: waiting for a second image";
    return false;
  }
  SlamFrame& reference = init_reference_;
  Rigid3d world_from_reference, current_from_world;
  if (!prior_->WorldFromDoc(reference.timestamp_ns, &world_from_reference) ||
      !prior_->DocFromWorld(current_.timestamp_ns, &current_from_world)) {
    init_reference_ = current_;
    init_attempts_ = 0;
    result->failure =
        "initialization: no localization pose for the metric scale";
    return false;
  }
  const Rigid3d predicted = current_from_world * world_from_reference;
  const double baseline = predicted.translation.norm();
  if (baseline < 1e-3) {
    result->failure = "initialization: the camera has not moved";
    return false;  // Keep the reference until it does.
  }

  const SlamCamera& camera = *current_.camera;
  InitMatchOptions match_options;
  const FeatureMatches matches =
      options_.trajectory_guided
          ? MatchAlongEpipolarSegments(
                camera, *reference.features, *current_.features, predicted,
                options_.init_min_depth_m, options_.init_max_depth_m,
                options_.init_epipolar_band_px, match_options)
          : MatchInWindow(*reference.features, *current_.features,
                          options_.init_window_fraction *
                              std::max(camera.width, camera.height),
                          match_options);
  if (static_cast<int>(matches.size()) < options_.min_init_matches) {
    return RejectInitialization(std::to_string(matches.size()) + " matches",
                                result);
  }
  std::vector<Eigen::Vector2d> points1, points2;
  for (const auto& [i1, i2] : matches) {
    points1.push_back(reference.features->points[i1].cast<double>());
    points2.push_back(current_.features->points[i2].cast<double>());
  }
  TwoViewOptions two_view = options_.two_view;
  two_view.sigma_px *= camera.scales[0];  // Level 0 of the proxy.
  two_view.min_parallax_deg = options_.min_init_parallax_deg;
  two_view.min_triangulated = options_.min_init_points;
  two_view.random_seed = reference.index * 1000003 + current_.index;
  if (options_.trajectory_guided) {
    two_view.motion_prior = predicted;
    two_view.max_prior_rotation_deg = options_.max_init_rotation_error_deg;
    two_view.max_prior_direction_deg = options_.max_init_direction_error_deg;
  }
  const TwoViewCamera two_view_camera{camera.pinhole.fx, camera.pinhole.fy,
                                      camera.pinhole.cx, camera.pinhole.cy};
  const TwoViewResult solution =
      InitializeTwoView(two_view_camera, points1, points2, two_view);
  if (!solution.success) return RejectInitialization(solution.failure, result);
  const double scale = baseline / solution.cam2_from_cam1.translation.norm();
  if (active_) {
    EndFragment("a new fragment started after " +
                    std::to_string(failed_frames_ + 1) + " failed image(s)",
                result);
  }
  result->new_keyframes =
      StartFragment(&reference, world_from_reference, solution.cam2_from_cam1,
                    matches, solution, scale);
  result->new_fragment = true;
  result->initial_baseline_m = baseline;
  result->num_inliers = num_inliers_;
  return true;
}

std::vector<std::shared_ptr<Keyframe>> DocTracker::StartFragment(
    SlamFrame* reference, const Rigid3d& world_from_reference,
    const Rigid3d& current_from_reference, const FeatureMatches& matches,
    const TwoViewResult& two_view, double scale) {
  fragment_ = static_cast<int>(submap_of_.size());
  int submap_id = 0;
  if (fragment_ > 0) {
    submap_id = map_->CreateSubMap(submap_of_.back(), reference->index,
                                   reference->timestamp_ns);
    map_->submap(submap_id).registered = false;  // Its own frame.
  } else {
    map_->submap(0).first_frame_index = reference->index;
    map_->submap(0).start_ns = reference->timestamp_ns;
  }
  submap_of_.push_back(submap_id);
  active_ = true;
  has_init_reference_ = false;
  init_attempts_ = 0;
  failed_frames_ = 0;
  last_keyframe_.reset();
  has_velocity_ = false;

  reference->ResetMatches();
  reference->cam_from_world = world_from_reference.Inverse();
  reference->has_pose = true;
  current_.ResetMatches();
  Rigid3d scaled = current_from_reference;
  scaled.translation *= scale;
  current_.cam_from_world = scaled * reference->cam_from_world;
  current_.has_pose = true;

  std::shared_ptr<Keyframe> first = AddKeyframe(*reference, true);
  map_->submap(submap_id).first_keyframe_id = first->id();
  std::shared_ptr<Keyframe> second = AddKeyframe(current_, true);
  int count = 0;
  for (size_t m = 0; m < matches.size(); ++m) {
    if (!two_view.triangulated[m]) continue;
    const Eigen::Vector3d point =
        world_from_reference * (two_view.points[m] * scale);
    std::shared_ptr<Landmark> landmark = map_->AddLandmark(point, first.get());
    Map::Associate(landmark, first.get(), matches[m].first);
    Map::Associate(landmark, second.get(), matches[m].second);
    current_.landmarks[matches[m].second] = landmark;
    landmark->UpdateDescriptor();
    landmark->UpdateNormalAndDepth();
    ++count;
  }
  first->UpdateConnections();
  second->UpdateConnections();
  num_inliers_ = count;
  return {first, second};
}

}  // namespace dcslam
