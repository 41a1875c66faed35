// A keyframe: a frame kept in the map, with its landmark associations, its
// covisibility links (weighted by shared landmarks) and its place in the
// spanning tree. Guarded by the owning Map's mutex.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "slam_frontend/map/frame.h"
#include "slam_frontend/map/landmark.h"

namespace dcslam {

class Keyframe : public std::enable_shared_from_this<Keyframe> {
 public:
  Keyframe(uint64_t id, int submap_id, const SlamFrame& frame);

  uint64_t id() const { return id_; }
  int submap_id() const { return submap_id_; }
  uint64_t frame_index() const { return frame_index_; }
  int64_t timestamp_ns() const { return timestamp_ns_; }
  const SlamCamera& camera() const { return *camera_; }
  const FrameFeatures& features() const { return *features_; }
  size_t size() const { return features_->size(); }

  Rigid3d cam_from_world;
  Eigen::Vector3d Center() const {
    return cam_from_world.Inverse().translation;
  }
  // The pose even after culling: a culled keyframe keeps its pose relative
  // to its parent, so frames referencing it follow later corrections.
  Rigid3d CurrentCamFromWorld() const;
  Eigen::Vector3d UnprojectStereo(size_t feature) const;
  // Median depth of its landmarks (for the triangulation baseline test).
  double SceneMedianDepth() const;

  // Landmark per feature (nullptr if none).
  const std::vector<std::shared_ptr<Landmark>>& landmarks() const {
    return landmarks_;
  }
  const std::shared_ptr<Landmark>& landmark(size_t i) const {
    return landmarks_[i];
  }
  void SetLandmark(size_t i, std::shared_ptr<Landmark> landmark);
  void EraseLandmark(size_t i) { landmarks_[i].reset(); }
  // Landmarks with at least `min_observations` observations (ORB-SLAM2's
  // TrackedMapPoints).
  int NumTrackedLandmarks(int min_observations) const;

  // Covisibility. UpdateConnections recomputes the weights from shared
  // landmarks (>= min_weight, or the single best if none reaches it),
  // updates the peers and, the first time, picks the spanning-tree parent.
  void UpdateConnections(int min_weight = 15);
  void AddConnection(Keyframe* other, int weight);
  void EraseConnection(Keyframe* other);
  int Weight(const Keyframe* other) const;
  // By decreasing weight (ties by id).
  std::vector<Keyframe*> Covisibles() const;
  std::vector<Keyframe*> BestCovisibles(size_t n) const;
  std::vector<Keyframe*> CovisiblesWithMinWeight(int min_weight) const;

  // Spanning tree: the parent is held shared so a culled chain stays valid.
  const std::shared_ptr<Keyframe>& parent() const { return parent_; }
  void SetParent(std::shared_ptr<Keyframe> parent);
  const std::map<uint64_t, Keyframe*>& children() const { return children_; }
  const std::map<uint64_t, Keyframe*>& loop_edges() const {
    return loop_edges_;
  }
  void AddLoopEdge(Keyframe* other);

  bool bad = false;
  // While > 0 the keyframe must not be culled (loop closing in progress,
  // sub-map anchors).
  int protect_count = 0;
  // Valid once bad: the pose relative to the parent at culling time.
  Rigid3d cam_from_parent;

 private:
  friend class Map;
  void SortConnections();

  uint64_t id_;
  int submap_id_;
  uint64_t frame_index_;
  int64_t timestamp_ns_;
  std::shared_ptr<const SlamCamera> camera_;
  std::shared_ptr<const FrameFeatures> features_;
  std::vector<std::shared_ptr<Landmark>> landmarks_;

  std::map<uint64_t, std::pair<Keyframe*, int>> connections_;
  std::vector<std::pair<Keyframe*, int>> ordered_connections_;
  bool has_been_connected_ = false;

  std::shared_ptr<Keyframe> parent_;
  std::map<uint64_t, Keyframe*> children_;
  std::map<uint64_t, Keyframe*> loop_edges_;
};

// The distinct non-bad landmarks of some keyframes, in first-seen order.
std::vector<std::shared_ptr<Landmark>> UniqueLandmarks(
    const std::vector<Keyframe*>& keyframes);

}  // namespace dcslam
