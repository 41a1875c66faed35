#include "slam_frontend/map/keyframe.h"

#include <algorithm>
#include <unordered_set>

namespace dcslam {

Keyframe::Keyframe(uint64_t id, int submap_id, const SlamFrame& frame)
    : cam_from_world(frame.cam_from_world),
      id_(id),
      submap_id_(submap_id),
      frame_index_(frame.index),
      timestamp_ns_(frame.timestamp_ns),
      camera_(frame.camera),
      features_(frame.features),
      landmarks_(frame.landmarks) {
  landmarks_.resize(features_->size());
}

Rigid3d Keyframe::CurrentCamFromWorld() const {
  if (!bad || parent_ == nullptr) return cam_from_world;
  return cam_from_parent * parent_->CurrentCamFromWorld();
}

Eigen::Vector3d Keyframe::UnprojectStereo(size_t feature) const {
  const Eigen::Vector3d point_cam = camera_->Unproject(
      features_->points[feature].cast<double>(), features_->depth[feature]);
  return cam_from_world.Inverse() * point_cam;
}

double Keyframe::SceneMedianDepth() const {
  std::vector<double> depths;
  depths.reserve(landmarks_.size());
  const Eigen::Matrix<double, 1, 3> row =
      cam_from_world.rotation.toRotationMatrix().row(2);
  const double tz = cam_from_world.translation.z();
  for (const auto& landmark : landmarks_) {
    if (landmark == nullptr || landmark->bad) continue;
    depths.push_back(row.dot(landmark->position) + tz);
  }
  if (depths.empty()) return 0.0;
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2,
                   depths.end());
  return depths[depths.size() / 2];
}

void Keyframe::SetLandmark(size_t i, std::shared_ptr<Landmark> landmark) {
  landmarks_[i] = std::move(landmark);
}

int Keyframe::NumTrackedLandmarks(int min_observations) const {
  int count = 0;
  for (const auto& landmark : landmarks_) {
    if (landmark == nullptr || landmark->bad) continue;
    if (landmark->num_observations() >= min_observations) ++count;
  }
  return count;
}

void Keyframe::UpdateConnections(int min_weight) {
  std::map<uint64_t, std::pair<Keyframe*, int>> counts;
  for (const auto& landmark : landmarks_) {
    if (landmark == nullptr || landmark->bad) continue;
    for (const auto& [kf_id, obs] : landmark->observations()) {
      if (kf_id == id_ || obs.keyframe->bad) continue;
      auto& entry = counts[kf_id];
      entry.first = obs.keyframe;
      ++entry.second;
    }
  }
  if (counts.empty()) return;
  std::pair<Keyframe*, int> best{nullptr, 0};
  for (const auto& [kf_id, entry] : counts) {
    if (entry.second > best.second) best = entry;
  }
  std::map<uint64_t, std::pair<Keyframe*, int>> kept;
  for (const auto& [kf_id, entry] : counts) {
    if (entry.second >= min_weight || entry.first == best.first) {
      kept[kf_id] = entry;
    }
  }
  // Links stay symmetric: every dropped peer forgets this keyframe too, so
  // no peer keeps a pointer to it once it is culled.
  for (auto& [kf_id, entry] : connections_) {
    if (kept.count(kf_id) == 0) entry.first->EraseConnection(this);
  }
  connections_ = std::move(kept);
  for (const auto& [kf_id, entry] : connections_) {
    entry.first->AddConnection(this, entry.second);
  }
  SortConnections();
  if (!has_been_connected_ && id_ != 0 && parent_ == nullptr) {
    // The first connection defines the spanning tree (ORB-SLAM2).
    // Older keyframes of the same sub-map only: the tree never gets a cycle,
    // and a sub-map's first keyframe stays its root.
    for (const auto& [kf, weight] : ordered_connections_) {
      if (kf->submap_id() == submap_id_ && kf->id() < id_) {
        SetParent(kf->shared_from_this());
        break;
      }
    }
  }
  has_been_connected_ = true;
}

void Keyframe::AddConnection(Keyframe* other, int weight) {
  auto& entry = connections_[other->id()];
  if (entry.first == other && entry.second == weight) return;
  entry = {other, weight};
  SortConnections();
}

void Keyframe::EraseConnection(Keyframe* other) {
  if (connections_.erase(other->id()) > 0) SortConnections();
}

int Keyframe::Weight(const Keyframe* other) const {
  const auto it = connections_.find(other->id());
  return it == connections_.end() ? 0 : it->second.second;
}

void Keyframe::SortConnections() {
  ordered_connections_.assign(connections_.size(), {nullptr, 0});
  size_t i = 0;
  for (const auto& [kf_id, entry] : connections_) {
    ordered_connections_[i++] = entry;
  }
  std::stable_sort(
      ordered_connections_.begin(), ordered_connections_.end(),
      [](const auto& a, const auto& b) { return a.second > b.second; });
}

std::vector<Keyframe*> Keyframe::Covisibles() const {
  return BestCovisibles(ordered_connections_.size());
}

std::vector<Keyframe*> Keyframe::BestCovisibles(size_t n) const {
  std::vector<Keyframe*> result;
  n = std::min(n, ordered_connections_.size());
  result.reserve(n);
  for (size_t i = 0; i < n; ++i)
    result.push_back(ordered_connections_[i].first);
  return result;
}

std::vector<Keyframe*> Keyframe::CovisiblesWithMinWeight(int min_weight) const {
  std::vector<Keyframe*> result;
  for (const auto& [kf, weight] : ordered_connections_) {
    if (weight < min_weight) break;
    result.push_back(kf);
  }
  return result;
}

void Keyframe::SetParent(std::shared_ptr<Keyframe> parent) {
  if (parent_ != nullptr) parent_->children_.erase(id_);
  parent_ = std::move(parent);
  if (parent_ != nullptr) parent_->children_[id_] = this;
}

void Keyframe::AddLoopEdge(Keyframe* other) {
  protect_count = std::max(protect_count, 1);
  loop_edges_[other->id()] = other;
}

std::vector<std::shared_ptr<Landmark>> UniqueLandmarks(
    const std::vector<Keyframe*>& keyframes) {
  std::vector<std::shared_ptr<Landmark>> result;
  std::unordered_set<uint64_t> seen;
  for (const Keyframe* keyframe : keyframes) {
    for (const auto& landmark : keyframe->landmarks()) {
      if (landmark != nullptr && !landmark->bad &&
          seen.insert(landmark->id()).second) {
        result.push_back(landmark);
      }
    }
  }
  return result;
}

}  // namespace dcslam
