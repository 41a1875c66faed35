// The localization map: keyframes, landmarks and the tree of sub-maps.
//
// Concurrency: one mutex guards the whole map (ORB-SLAM2's map-update
// lock). Tracking, local mapping and loop closing take it around every
// access and release it while solving (e.g. bundle adjustment works on a
// copy). Keyframes and landmarks never lock on their own, which keeps the
// locking order trivial.
//
// Sub-maps: tracking loss spawns a child sub-map initialized from stereo at
// the constant-velocity pose. Keyframes of all sub-maps share one world
// frame; a "registered" sub-map's placement is trusted (short gap), a
// private one's is only a guess until loop closing merges it.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "slam_frontend/map/keyframe.h"
#include "slam_frontend/map/landmark.h"

namespace dcslam {

struct SubMap {
  int id = 0;
  int parent_id = -1;      // -1 for the root.
  bool registered = true;  // The root is registered by definition.
  int merged_into = -1;    // Set by loop closing.
  uint64_t first_frame_index = 0;
  int64_t start_ns = 0;
  // The parent's last keyframe before the loss (constant-velocity anchor).
  uint64_t anchor_keyframe_id = 0;
  bool has_anchor = false;
  uint64_t first_keyframe_id = 0;
  std::vector<int> children;
};

class Map {
 public:
  Map();

  std::mutex& mutex() const { return mutex_; }

  // Bumped by every global correction (loop closing, global BA). Work done
  // on a copy of the map (local BA) is dropped if the epoch changed meanwhile.
  uint64_t correction_epoch = 0;

  std::shared_ptr<Keyframe> AddKeyframe(const SlamFrame& frame, int submap_id);
  std::shared_ptr<Landmark> AddLandmark(const Eigen::Vector3d& position,
                                        Keyframe* reference_keyframe);
  // Links the landmark and a keyframe feature both ways.
  static void Associate(const std::shared_ptr<Landmark>& landmark,
                        Keyframe* keyframe, uint32_t feature);

  // Marks the landmark bad and detaches it from every keyframe.
  void EraseLandmark(const std::shared_ptr<Landmark>& landmark);
  // Moves every observation of `old_landmark` to `survivor` (fusion).
  void ReplaceLandmark(const std::shared_ptr<Landmark>& old_landmark,
                       const std::shared_ptr<Landmark>& survivor);
  // Culls a keyframe: detaches its observations and connections and hands
  // its children to other keyframes. Returns false if it is protected.
  bool EraseKeyframe(const std::shared_ptr<Keyframe>& keyframe);
  // Erases one keyframe-landmark association (e.g. a BA outlier); erases the
  // landmark too if at most 2 observations remain (a stereo one counts 2).
  void EraseObservation(Keyframe* keyframe, size_t feature);

  std::shared_ptr<Keyframe> GetKeyframe(uint64_t id) const;
  std::shared_ptr<Landmark> GetLandmark(uint64_t id) const;
  // Ordered by id.
  std::vector<std::shared_ptr<Keyframe>> Keyframes() const;
  std::vector<std::shared_ptr<Landmark>> Landmarks() const;
  size_t NumKeyframes() const { return keyframes_.size(); }
  size_t NumLandmarks() const { return landmarks_.size(); }
  uint64_t NumKeyframesCreated() const { return next_keyframe_id_; }

  int CreateSubMap(int parent_id, uint64_t first_frame_index, int64_t start_ns);
  SubMap& submap(int id);
  const SubMap& submap(int id) const;
  const std::vector<SubMap>& submaps() const { return submaps_; }
  // Follows merges to the sub-map a keyframe effectively belongs to.
  int EffectiveSubMap(int submap_id) const;
  // Sub-maps whose keyframes share one consistent frame: a registered
  // sub-map belongs to its parent's group.
  int FrameGroup(int submap_id) const;

 private:
  void ReassignChildren(Keyframe* keyframe);

  mutable std::mutex mutex_;
  uint64_t next_keyframe_id_ = 0;
  uint64_t next_landmark_id_ = 0;
  std::map<uint64_t, std::shared_ptr<Keyframe>> keyframes_;
  std::map<uint64_t, std::shared_ptr<Landmark>> landmarks_;
  std::vector<SubMap> submaps_;
};

}  // namespace dcslam
