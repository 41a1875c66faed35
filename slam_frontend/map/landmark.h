// A 3D map point seen by keyframes. All members are guarded by the owning
// Map's mutex; nothing here locks on its own.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>

#include "slam_frontend/features/orb_descriptor.h"

namespace dcslam {

class Keyframe;

struct LandmarkObservation {
  Keyframe* keyframe = nullptr;  // Non-owning; erased when culled.
  uint32_t feature = 0;
};

class Landmark {
 public:
  Landmark(uint64_t id, const Eigen::Vector3d& position,
           Keyframe* reference_keyframe);

  uint64_t id() const { return id_; }
  uint64_t first_keyframe_id() const { return first_keyframe_id_; }
  int submap_id() const { return submap_id_; }

  Eigen::Vector3d position;
  // Mean viewing direction (unit) and the distance range over which the point
  // is expected to be detected (scale invariance).
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double min_distance = 0.0;
  double max_distance = 0.0;
  // The observation descriptor closest (median) to all others.
  OrbDescriptor descriptor{};
  // Keyframe whose viewpoint defines min/max_distance; replaced when it is
  // culled.
  Keyframe* reference_keyframe = nullptr;

  // Counts for culling: how often the point should have been seen and how
  // often it was actually matched.
  int num_visible = 1;
  int num_found = 1;
  double FoundRatio() const {
    return static_cast<double>(num_found) / num_visible;
  }

  bool bad = false;
  // Set when fused into another landmark; follow to the survivor.
  std::shared_ptr<Landmark> replaced_by;

  // Ordered by keyframe id, so iteration is deterministic.
  const std::map<uint64_t, LandmarkObservation>& observations() const {
    return observations_;
  }
  // Stereo observations count twice (ORB-SLAM2).
  int num_observations() const { return num_observations_; }
  void AddObservation(Keyframe* keyframe, uint32_t feature);
  // Returns the number of observations left.
  int EraseObservation(const Keyframe* keyframe);
  void ClearObservations();
  bool IsObservedBy(const Keyframe* keyframe) const;
  // Feature index in `keyframe`, or -1.
  int FeatureIn(const Keyframe* keyframe) const;

  void UpdateDescriptor();
  void UpdateNormalAndDepth();

 private:
  uint64_t id_;
  uint64_t first_keyframe_id_;
  int submap_id_;
  int num_observations_ = 0;
  std::map<uint64_t, LandmarkObservation> observations_;
};

}  // namespace dcslam
