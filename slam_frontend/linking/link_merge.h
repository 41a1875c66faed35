// Internals of the fragment linker (include only from slam_frontend/linking):
// turns validated correspondences into landmark merges and new observations.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "colmap_ext/scene/reconstruction.h"
#include "slam_frontend/linking/link_matching.h"

namespace dcslam {
namespace link_internal {

struct MergeStats {
  int64_t votes = 0;
  int64_t merges = 0;
  int64_t refused = 0;
  int64_t added = 0;
  int64_t dropped = 0;
};

// A correspondence whose keypoint observes a landmark (or that shares its
// keypoint with another correspondence) votes to merge the two; a pair
// merges with >= min_merge_votes votes when each is the other's strict best
// within the other's frame group, and unless the union would hold two
// landmarks of one frame group. A merged landmark keeps the position,
// colour and id of its member with the longest track and one observation
// per image (the smallest reprojection error, each against its own
// landmark). A keypoint without a landmark gets an observation of the
// (merged) landmark it matched. `images` is keyed by image id.
MergeStats ApplyCorrespondences(
    const std::vector<Correspondence>& matches,
    const std::vector<LinkLandmark>& landmarks,
    const std::map<image_t, const LinkImage*>& images,
    const FragmentLinkerOptions& options, Reconstruction* model);

}  // namespace link_internal
}  // namespace dcslam
