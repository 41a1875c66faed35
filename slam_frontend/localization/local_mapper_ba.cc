// Local bundle adjustment of LocalMapper: the keyframe, its covisibles and
// their landmarks are refined; keyframes that also see those landmarks are
// held fixed. Solved on a copy with the map unlocked.
#include <unordered_map>

#include "slam_frontend/localization/local_mapper.h"

namespace dcslam {
namespace {

struct LocalWindow {
  std::vector<Keyframe*> keyframes;  // Free first, then fixed.
  std::vector<std::shared_ptr<Landmark>> landmarks;
  BundleProblem problem;
  // Per problem observation: keyframe and feature, to erase outliers.
  std::vector<std::pair<Keyframe*, uint32_t>> observation_of;
  uint64_t epoch = 0;
};

void BuildWindow(Map* map, Keyframe* keyframe, LocalWindow* window) {
  const int group = map->FrameGroup(keyframe->submap_id());
  std::unordered_map<uint64_t, uint32_t> pose_index;
  auto add_pose = [&](Keyframe* kf, bool fixed) {
    if (!pose_index.emplace(kf->id(), window->keyframes.size()).second) return;
    window->keyframes.push_back(kf);
    window->problem.cam_from_world.push_back(kf->cam_from_world);
    // Sub-map roots carry the gauge (ORB-SLAM2 fixes keyframe 0).
    window->problem.pose_fixed.push_back(fixed || kf->parent() == nullptr);
  };
  add_pose(keyframe, false);
  for (Keyframe* neighbor : keyframe->Covisibles()) {
    if (!neighbor->bad && map->FrameGroup(neighbor->submap_id()) == group) {
      add_pose(neighbor, false);
    }
  }
  const size_t num_local = window->keyframes.size();
  std::unordered_map<uint64_t, uint32_t> point_index;
  for (size_t k = 0; k < num_local; ++k) {
    for (const auto& landmark : window->keyframes[k]->landmarks()) {
      if (landmark == nullptr || landmark->bad) continue;
      if (point_index.emplace(landmark->id(), window->landmarks.size())
              .second) {
        window->landmarks.push_back(landmark);
        window->problem.points.push_back(landmark->position);
      }
    }
  }
  for (size_t p = 0; p < window->landmarks.size(); ++p) {
    for (const auto& [kf_id, obs] : window->landmarks[p]->observations()) {
      Keyframe* kf = obs.keyframe;
      if (kf->bad) continue;
      if (pose_index.count(kf_id) == 0) {
        if (map->FrameGroup(kf->submap_id()) != group) continue;
        add_pose(kf, true);
      }
      BundleProblem::Obs o;
      o.pose = pose_index.at(kf_id);
      o.point = static_cast<uint32_t>(p);
      o.obs = FeatureObservation(kf->camera(), kf->features(), obs.feature);
      window->problem.observations.push_back(o);
      window->observation_of.emplace_back(kf, obs.feature);
    }
  }
  window->epoch = map->correction_epoch;
}

}  // namespace

void LocalMapper::LocalBundleAdjustment(
    const std::shared_ptr<Keyframe>& keyframe) {
  LocalWindow window;
  StereoCamera camera;
  {
    std::lock_guard<std::mutex> lock(map_->mutex());
    if (keyframe->bad) return;
    BuildWindow(map_, keyframe.get(), &window);
    camera = keyframe->camera().pinhole;
  }
  bool any_free = false;
  for (char fixed : window.problem.pose_fixed) any_free |= !fixed;
  if (window.problem.observations.empty() || window.landmarks.empty()) return;
  (void)any_free;  // Points alone are still worth refining.

  BundleAdjusterOptions options = options_.bundle_adjuster;
  options.cancel = &interrupt_ba_;
  std::vector<char> is_outlier;
  const BundleAdjusterResult result =
      AdjustBundle(camera, options, &window.problem, &is_outlier);
  stats_.num_bundle_adjustments++;
  if (result.cancelled) {
    stats_.num_interrupted_bundle_adjustments++;
    return;
  }

  std::lock_guard<std::mutex> lock(map_->mutex());
  if (map_->correction_epoch != window.epoch) return;  // Loop corrected.
  for (size_t k = 0; k < window.keyframes.size(); ++k) {
    if (!window.problem.pose_fixed[k] && !window.keyframes[k]->bad) {
      window.keyframes[k]->cam_from_world = window.problem.cam_from_world[k];
    }
  }
  for (size_t o = 0; o < is_outlier.size(); ++o) {
    if (!is_outlier[o]) continue;
    const auto [kf, feature] = window.observation_of[o];
    const auto& landmark =
        window.landmarks[window.problem.observations[o].point];
    if (!kf->bad && kf->landmark(feature) == landmark) {
      map_->EraseObservation(kf, feature);
    }
  }
  for (size_t p = 0; p < window.landmarks.size(); ++p) {
    const auto& landmark = window.landmarks[p];
    if (landmark->bad) continue;
    landmark->position = window.problem.points[p];
    landmark->UpdateNormalAndDepth();
  }
}

}  // namespace dcslam
