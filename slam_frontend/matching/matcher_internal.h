// Helpers shared by matcher.cc and matcher_keyframe.cc (not public API).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/util/check.h"
#include "slam_frontend/map/frame.h"
#include "slam_frontend/map/landmark.h"
#include "slam_frontend/map/slam_camera.h"
#include "slam_frontend/matching/matcher.h"

namespace dcslam {
namespace matching_internal {

// ORB-SLAM's chi2 gates (95%, 2 and 3 dof) and epipolar gate (1 dof).
constexpr double kChi2Mono = 5.99;
constexpr double kChi2Stereo = 7.8;
constexpr double kChi2Epipolar = 3.84;
// Fusion and loop searches only accept views within 60 deg of the normal.
constexpr double kMinViewCos = 0.5;

void CheckCamera(const SlamCamera& camera, const char* where);

// Pyramid level of feature i, validated against the camera's ladder.
inline int Level(const SlamCamera& camera, const FrameFeatures& features,
                 size_t i) {
  const int level = features.octave(i);
  DCSLAM_CHECK(level >= 0 && level < camera.num_levels(),
               "Matcher: feature " << i << " has octave " << level
                                   << " outside the camera's "
                                   << camera.num_levels() << " levels");
  return level;
}

inline bool HasLandmark(const std::shared_ptr<Landmark>& landmark) {
  return landmark != nullptr && !landmark->bad;
}

// Pose-dependent part of ProjectLandmark, computed once per search.
class Projector {
 public:
  Projector(const SlamCamera& camera, const Rigid3d& cam_from_world)
      : camera_(camera),
        rotation_(cam_from_world.rotation.toRotationMatrix()),
        translation_(cam_from_world.translation),
        center_(-rotation_.transpose() * translation_) {}

  Eigen::Vector3d ToCam(const Eigen::Vector3d& point_world) const {
    return rotation_ * point_world + translation_;
  }
  const Eigen::Vector3d& center() const { return center_; }
  bool Project(const std::shared_ptr<Landmark>& landmark, double min_view_cos,
               ProjectedLandmark* projected) const;

 private:
  const SlamCamera& camera_;
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d translation_;
  Eigen::Vector3d center_;
};

// Landmarks already present somewhere (frame slots, loop matches), for
// O(log n) duplicate checks.
class LandmarkSet {
 public:
  explicit LandmarkSet(const std::vector<std::shared_ptr<Landmark>>& slots) {
    members_.reserve(slots.size());
    for (const auto& landmark : slots) {
      if (HasLandmark(landmark)) members_.push_back(landmark.get());
    }
    std::sort(members_.begin(), members_.end());
  }
  bool Contains(const Landmark* landmark) const {
    return std::binary_search(members_.begin(), members_.end(), landmark);
  }

 private:
  std::vector<const Landmark*> members_;
};

}  // namespace matching_internal
}  // namespace dcslam
