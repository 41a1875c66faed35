// Bundle adjustment of one consistent frame group of a SLAM map (all its
// keyframes and landmarks), shared by loop closing's global BA and the
// documentation fragments' final BA. The caller holds the map mutex.
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "slam_frontend/map/map.h"
#include "slam_frontend/optimization/bundle_adjuster.h"

namespace dcslam {

// Keyframes of a frame group, ordered by id, with their index.
struct GroupIndex {
  std::vector<std::shared_ptr<Keyframe>> keyframes;
  std::unordered_map<uint64_t, uint32_t> index;
};
GroupIndex IndexGroup(const Map& map, int group);

// Registered sub-maps are tied to their parent's last keyframe by the
// constant-velocity bridge: (anchor index, first keyframe index).
std::vector<std::pair<uint32_t, uint32_t>> SubMapTies(const Map& map,
                                                      const GroupIndex& g);

// Refines every keyframe pose (the group's oldest holds the gauge) and
// landmark, with the sub-map ties as relative-pose terms; erases outlier
// observations and bumps map->correction_epoch. False (nothing done) for
// fewer than two keyframes or no observations.
bool BundleAdjustFrameGroup(Map* map, int frame_group,
                            const BundleAdjusterOptions& options);

}  // namespace dcslam
