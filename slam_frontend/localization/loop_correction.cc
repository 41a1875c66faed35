// Loop correction and sub-map merging of LoopCloser. The caller holds the
// map mutex, so tracking and local mapping wait; local BAs started before
// are dropped through Map::correction_epoch.
#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "slam_frontend/localization/loop_closer.h"

namespace dcslam {
namespace {

// Moves a landmark with the keyframe that created it:
// X' = world_from_cam_new * cam_from_world_old * X.
Eigen::Vector3d Reanchor(const Rigid3d& old_cam_from_world,
                         const Rigid3d& new_cam_from_world,
                         const Eigen::Vector3d& point) {
  return new_cam_from_world.Inverse() * (old_cam_from_world * point);
}

}  // namespace

void LoopCloser::CorrectLoop(const std::shared_ptr<Keyframe>& keyframe,
                             const Candidate& loop) {
  map_->correction_epoch++;
  keyframe->UpdateConnections();
  // The keyframe's neighbourhood moves rigidly with it to the loop pose.
  std::vector<Keyframe*> connected = keyframe->Covisibles();
  // Keyframes tracking made after this one (still queued for local mapping,
  // so without links yet) move with it too, or tracking would continue in
  // the uncorrected frame.
  const int group = map_->FrameGroup(keyframe->submap_id());
  for (const auto& kf : map_->Keyframes()) {
    if (kf->id() > keyframe->id() &&
        map_->FrameGroup(kf->submap_id()) == group &&
        std::find(connected.begin(), connected.end(), kf.get()) ==
            connected.end()) {
      connected.push_back(kf.get());
    }
  }
  connected.push_back(keyframe.get());
  const Rigid3d world_from_keyframe = keyframe->cam_from_world.Inverse();
  std::map<uint64_t, Rigid3d> original, corrected;
  for (Keyframe* kf : connected) {
    original[kf->id()] = kf->cam_from_world;
    corrected[kf->id()] =
        kf->cam_from_world * world_from_keyframe * loop.cam_from_world;
  }
  // Landmark -> the keyframe that moved it, so the essential graph's
  // re-anchoring does not apply the correction twice.
  std::map<uint64_t, uint64_t> moved;
  for (Keyframe* kf : connected) {
    for (const auto& landmark : kf->landmarks()) {
      if (landmark == nullptr || landmark->bad) continue;
      if (!moved.emplace(landmark->id(), kf->id()).second) continue;
      landmark->position =
          Reanchor(original[kf->id()], corrected[kf->id()], landmark->position);
    }
    kf->cam_from_world = corrected[kf->id()];
  }
  for (Keyframe* kf : connected) {
    for (const auto& landmark : kf->landmarks()) {
      if (landmark != nullptr && !landmark->bad) {
        landmark->UpdateNormalAndDepth();
      }
    }
  }
  FuseLoopLandmarks(connected, corrected, loop);

  // Links the fusion created between the neighbourhood and the rest.
  std::map<uint64_t, std::set<uint64_t>> new_links;
  for (Keyframe* kf : connected) {
    const std::vector<Keyframe*> before = kf->Covisibles();
    kf->UpdateConnections();
    std::set<uint64_t> links;
    for (Keyframe* other : kf->Covisibles()) links.insert(other->id());
    for (Keyframe* other : before) links.erase(other->id());
    for (Keyframe* other : connected) links.erase(other->id());
    if (!links.empty()) new_links[kf->id()] = links;
  }
  OptimizeEssentialGraph(group, loop.keyframe.get(), original, new_links,
                         moved);
  keyframe->AddLoopEdge(loop.keyframe.get());
  loop.keyframe->AddLoopEdge(keyframe.get());
  stats_.num_loops_corrected++;
}

void LoopCloser::MergeGroups(const std::shared_ptr<Keyframe>& keyframe,
                             const Candidate& loop) {
  map_->correction_epoch++;
  const int moving_group = map_->FrameGroup(keyframe->submap_id());
  // old_from_new maps the keyframe's group onto the candidate's.
  const Rigid3d old_from_new =
      loop.cam_from_world.Inverse() * keyframe->cam_from_world;
  const Rigid3d new_from_old = old_from_new.Inverse();
  std::unordered_set<uint64_t> moved;
  for (const auto& kf : map_->Keyframes()) {
    if (map_->FrameGroup(kf->submap_id()) != moving_group) continue;
    kf->cam_from_world = kf->cam_from_world * new_from_old;
    for (const auto& landmark : kf->landmarks()) {
      if (landmark == nullptr || landmark->bad) continue;
      if (moved.insert(landmark->id()).second) {
        landmark->position = old_from_new * landmark->position;
      }
    }
  }
  // The moving group's root sub-map now lives in the candidate's frame.
  const int root = moving_group;
  map_->submap(root).merged_into = loop.keyframe->submap_id();

  std::vector<Keyframe*> connected = keyframe->Covisibles();
  connected.push_back(keyframe.get());
  std::map<uint64_t, Rigid3d> poses;
  for (Keyframe* kf : connected) poses[kf->id()] = kf->cam_from_world;
  FuseLoopLandmarks(connected, poses, loop);
  for (Keyframe* kf : connected) kf->UpdateConnections();
  keyframe->AddLoopEdge(loop.keyframe.get());
  loop.keyframe->AddLoopEdge(keyframe.get());
  stats_.num_submap_merges++;
}

void LoopCloser::FuseLoopLandmarks(const std::vector<Keyframe*>& keyframes,
                                   const std::map<uint64_t, Rigid3d>& poses,
                                   const Candidate& loop) {
  // The verified matches first: the loop's landmark replaces the current.
  for (size_t i = 0; i < loop.matches.size(); ++i) {
    const auto& loop_landmark = loop.matches[i];
    if (loop_landmark == nullptr || loop_landmark->bad) continue;
    Keyframe* query = keyframes.back();
    const auto current = query->landmark(i);
    if (current == loop_landmark) continue;
    if (current != nullptr && !current->bad) {
      map_->ReplaceLandmark(current, loop_landmark);
    } else if (!loop_landmark->IsObservedBy(query)) {
      Map::Associate(loop_landmark, query, static_cast<uint32_t>(i));
      loop_landmark->UpdateDescriptor();
    }
  }
  // Collected by Verify; the matcher skips any the step above made bad.
  const std::vector<std::shared_ptr<Landmark>>& loop_landmarks =
      loop.neighborhood_landmarks;
  for (Keyframe* kf : keyframes) {
    std::vector<std::pair<std::shared_ptr<Landmark>, std::shared_ptr<Landmark>>>
        replace;
    matcher_.FuseWithPose(map_, kf, poses.at(kf->id()), loop_landmarks, 4.0f,
                          &replace);
    for (const auto& [existing, candidate] : replace) {
      if (!existing->bad && !candidate->bad) {
        map_->ReplaceLandmark(existing, candidate);
      }
    }
  }
}

}  // namespace dcslam
