#include "slam_frontend/map/landmark.h"

#include <algorithm>
#include <vector>

#include "slam_frontend/map/keyframe.h"

namespace dcslam {

Landmark::Landmark(uint64_t id, const Eigen::Vector3d& position,
                   Keyframe* reference_keyframe)
    : position(position),
      reference_keyframe(reference_keyframe),
      id_(id),
      first_keyframe_id_(reference_keyframe ? reference_keyframe->id() : 0),
      submap_id_(reference_keyframe ? reference_keyframe->submap_id() : 0) {}

void Landmark::AddObservation(Keyframe* keyframe, uint32_t feature) {
  if (!observations_
           .emplace(keyframe->id(), LandmarkObservation{keyframe, feature})
           .second) {
    return;
  }
  num_observations_ += keyframe->features().HasStereo(feature) ? 2 : 1;
}

int Landmark::EraseObservation(const Keyframe* keyframe) {
  const auto it = observations_.find(keyframe->id());
  if (it == observations_.end()) return num_observations_;
  num_observations_ -=
      keyframe->features().HasStereo(it->second.feature) ? 2 : 1;
  observations_.erase(it);
  if (reference_keyframe == keyframe) {
    reference_keyframe = observations_.empty()
                             ? nullptr
                             : observations_.begin()->second.keyframe;
  }
  return num_observations_;
}

void Landmark::ClearObservations() {
  observations_.clear();
  num_observations_ = 0;
}

bool Landmark::IsObservedBy(const Keyframe* keyframe) const {
  return observations_.count(keyframe->id()) > 0;
}

int Landmark::FeatureIn(const Keyframe* keyframe) const {
  const auto it = observations_.find(keyframe->id());
  return it == observations_.end() ? -1 : static_cast<int>(it->second.feature);
}

void Landmark::UpdateDescriptor() {
  std::vector<const OrbDescriptor*> descriptors;
  descriptors.reserve(observations_.size());
  for (const auto& [id, obs] : observations_) {
    if (obs.keyframe->bad) continue;
    descriptors.push_back(&obs.keyframe->features().descriptors[obs.feature]);
  }
  if (descriptors.empty()) return;
  // The descriptor with the least median distance to the others.
  const size_t n = descriptors.size();
  int best_median = 1 << 30;
  size_t best = 0;
  std::vector<int> distances(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      distances[j] = HammingDistance(*descriptors[i], *descriptors[j]);
    }
    std::nth_element(distances.begin(), distances.begin() + (n - 1) / 2,
                     distances.end());
    const int median = distances[(n - 1) / 2];
    if (median < best_median) {
      best_median = median;
      best = i;
    }
  }
  descriptor = *descriptors[best];
}

void Landmark::UpdateNormalAndDepth() {
  if (observations_.empty() || reference_keyframe == nullptr) return;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const auto& [id, obs] : observations_) {
    const Eigen::Vector3d ray = position - obs.keyframe->Center();
    const double norm = ray.norm();
    if (norm <= 0.0) continue;
    sum += ray / norm;
    ++count;
  }
  if (count == 0 || sum.norm() <= 0.0) return;
  normal = sum.normalized();
  const int feature = FeatureIn(reference_keyframe);
  if (feature < 0) return;
  const SlamCamera& camera = reference_keyframe->camera();
  const double distance = (position - reference_keyframe->Center()).norm();
  const int level = reference_keyframe->features().octave(feature);
  max_distance = distance * camera.scales[level];
  min_distance = max_distance / camera.scales[camera.num_levels() - 1];
}

}  // namespace dcslam
