// Spatially even keypoint selection by quadtree (the idea of ORB-SLAM's
// DistributeOctTree): split the region into cells until there are as many
// non-empty cells as the budget, then keep the strongest keypoint per cell.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace dcslam {

struct DistributionCandidate {
  Eigen::Vector2f pt;
  float response = 0.f;
};

// Returns the indices (ascending) of at most `budget` candidates spread over
// the box [min, max). Candidates outside the box are clamped into it. Nodes
// are split coarsest first and, within a depth, most populated first; the
// roots are ~square (round(w / h) x round(h / w) of them). If the last
// splits overshoot the budget, the weakest picks are dropped. Ties go to
// the lower index, so the result is deterministic.
std::vector<int> DistributeQuadtree(
    const std::vector<DistributionCandidate>& candidates,
    const Eigen::Vector2f& min, const Eigen::Vector2f& max, int budget);

}  // namespace dcslam
