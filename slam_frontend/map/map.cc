#include "slam_frontend/map/map.h"

#include <set>

#include "colmap_ext/util/check.h"

namespace dcslam {

Map::Map() { submaps_.push_back(SubMap{}); }

std::shared_ptr<Keyframe> Map::AddKeyframe(const SlamFrame& frame,
                                           int submap_id) {
  auto keyframe =
      std::make_shared<Keyframe>(next_keyframe_id_++, submap_id, frame);
  keyframes_[keyframe->id()] = keyframe;
  return keyframe;
}

std::shared_ptr<Landmark> Map::AddLandmark(const Eigen::Vector3d& position,
                                           Keyframe* reference_keyframe) {
  auto landmark = std::make_shared<Landmark>(next_landmark_id_++, position,
                                             reference_keyframe);
  landmarks_[landmark->id()] = landmark;
  return landmark;
}

void Map::Associate(const std::shared_ptr<Landmark>& landmark,
                    Keyframe* keyframe, uint32_t feature) {
  keyframe->SetLandmark(feature, landmark);
  landmark->AddObservation(keyframe, feature);
}

void Map::EraseLandmark(const std::shared_ptr<Landmark>& landmark) {
  if (landmark == nullptr || landmark->bad) return;
  landmark->bad = true;
  for (const auto& [kf_id, obs] : landmark->observations()) {
    if (obs.keyframe->landmark(obs.feature) == landmark) {
      obs.keyframe->EraseLandmark(obs.feature);
    }
  }
  landmark->ClearObservations();
  landmarks_.erase(landmark->id());
}

void Map::ReplaceLandmark(const std::shared_ptr<Landmark>& old_landmark,
                          const std::shared_ptr<Landmark>& survivor) {
  if (old_landmark == survivor || old_landmark->bad || survivor->bad) return;
  const auto observations = old_landmark->observations();
  old_landmark->ClearObservations();
  old_landmark->bad = true;
  old_landmark->replaced_by = survivor;
  for (const auto& [kf_id, obs] : observations) {
    if (!survivor->IsObservedBy(obs.keyframe)) {
      Associate(survivor, obs.keyframe, obs.feature);
    } else {
      obs.keyframe->EraseLandmark(obs.feature);
    }
  }
  survivor->num_found += old_landmark->num_found;
  survivor->num_visible += old_landmark->num_visible;
  survivor->UpdateDescriptor();
  survivor->UpdateNormalAndDepth();
  landmarks_.erase(old_landmark->id());
}

void Map::EraseObservation(Keyframe* keyframe, size_t feature) {
  const std::shared_ptr<Landmark> landmark = keyframe->landmark(feature);
  if (landmark == nullptr) return;
  keyframe->EraseLandmark(feature);
  if (landmark->EraseObservation(keyframe) <= 2) {
    EraseLandmark(landmark);
  } else {
    landmark->UpdateDescriptor();
    landmark->UpdateNormalAndDepth();
  }
}

bool Map::EraseKeyframe(const std::shared_ptr<Keyframe>& keyframe) {
  if (keyframe->bad) return true;
  if (keyframe->protect_count > 0 || keyframe->parent() == nullptr) {
    return false;  // Protected, or a sub-map's first keyframe (tree root).
  }
  for (Keyframe* other : keyframe->Covisibles()) {
    other->EraseConnection(keyframe.get());
  }
  keyframe->connections_.clear();
  keyframe->ordered_connections_.clear();
  for (size_t i = 0; i < keyframe->size(); ++i) {
    const std::shared_ptr<Landmark> landmark = keyframe->landmark(i);
    if (landmark == nullptr) continue;
    keyframe->EraseLandmark(i);
    if (landmark->EraseObservation(keyframe.get()) <= 2) {
      EraseLandmark(landmark);
    }
  }
  ReassignChildren(keyframe.get());
  keyframe->cam_from_parent =
      keyframe->cam_from_world * keyframe->parent()->cam_from_world.Inverse();
  keyframe->bad = true;
  keyframes_.erase(keyframe->id());
  return true;
}

// ORB-SLAM2's spanning-tree repair: each child is re-attached to the
// candidate (the culled keyframe's parent, or an already re-attached
// sibling) it shares the most landmarks with.
void Map::ReassignChildren(Keyframe* keyframe) {
  std::map<uint64_t, Keyframe*> candidates{
      {keyframe->parent()->id(), keyframe->parent().get()}};
  std::map<uint64_t, Keyframe*> children = keyframe->children();
  while (!children.empty()) {
    Keyframe* best_child = nullptr;
    Keyframe* best_parent = nullptr;
    int best_weight = -1;
    for (const auto& [child_id, child] : children) {
      if (child->bad) continue;
      for (const auto& [cand_id, candidate] : candidates) {
        const int weight = child->Weight(candidate);
        if (weight > best_weight) {
          best_weight = weight;
          best_child = child;
          best_parent = candidate;
        }
      }
    }
    if (best_child == nullptr || best_weight <= 0) break;
    best_child->SetParent(best_parent->shared_from_this());
    candidates[best_child->id()] = best_child;
    children.erase(best_child->id());
  }
  // Children without a shared landmark go to the culled keyframe's parent.
  for (const auto& [child_id, child] : children) {
    child->SetParent(keyframe->parent());
  }
  keyframe->parent()->children_.erase(keyframe->id());
}

std::shared_ptr<Keyframe> Map::GetKeyframe(uint64_t id) const {
  const auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : it->second;
}

std::shared_ptr<Landmark> Map::GetLandmark(uint64_t id) const {
  const auto it = landmarks_.find(id);
  return it == landmarks_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<Keyframe>> Map::Keyframes() const {
  std::vector<std::shared_ptr<Keyframe>> result;
  result.reserve(keyframes_.size());
  for (const auto& [id, keyframe] : keyframes_) result.push_back(keyframe);
  return result;
}

std::vector<std::shared_ptr<Landmark>> Map::Landmarks() const {
  std::vector<std::shared_ptr<Landmark>> result;
  result.reserve(landmarks_.size());
  for (const auto& [id, landmark] : landmarks_) result.push_back(landmark);
  return result;
}

int Map::CreateSubMap(int parent_id, uint64_t first_frame_index,
                      int64_t start_ns) {
  DCSLAM_CHECK(parent_id >= 0 && parent_id < static_cast<int>(submaps_.size()),
               "CreateSubMap: unknown parent sub-map " << parent_id);
  SubMap submap;
  submap.id = static_cast<int>(submaps_.size());
  submap.parent_id = parent_id;
  submap.registered = false;
  submap.first_frame_index = first_frame_index;
  submap.start_ns = start_ns;
  submaps_.push_back(submap);
  submaps_[parent_id].children.push_back(submap.id);
  return submap.id;
}

SubMap& Map::submap(int id) {
  DCSLAM_CHECK(id >= 0 && id < static_cast<int>(submaps_.size()),
               "unknown sub-map " << id);
  return submaps_[id];
}

const SubMap& Map::submap(int id) const {
  DCSLAM_CHECK(id >= 0 && id < static_cast<int>(submaps_.size()),
               "unknown sub-map " << id);
  return submaps_[id];
}

int Map::EffectiveSubMap(int submap_id) const {
  std::set<int> seen;
  while (submaps_[submap_id].merged_into >= 0 &&
         seen.insert(submap_id).second) {
    submap_id = submaps_[submap_id].merged_into;
  }
  return submap_id;
}

int Map::FrameGroup(int submap_id) const {
  submap_id = EffectiveSubMap(submap_id);
  while (submaps_[submap_id].parent_id >= 0 && submaps_[submap_id].registered) {
    submap_id = EffectiveSubMap(submaps_[submap_id].parent_id);
  }
  return submap_id;
}

}  // namespace dcslam
