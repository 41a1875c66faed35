// Point-set alignment by Umeyama's closed form (equivalent to Horn's
// quaternion method): weighted SE3 / Sim3, rotation-only, and a RANSAC
// wrapper for sets with outliers.
#pragma once

#include <cstdint>
#include <vector>

#include "colmap_ext/geometry/sim3.h"

namespace dcslam {

enum class AlignmentModel {
  kSim3,      // scale, rotation, translation
  kRigid3,    // rotation, translation (scale fixed to 1)
  kRotation,  // rotation about the origin only
};

// Least-squares dst ~ T * src. `weights` may be empty (all 1) or one
// non-negative weight per point. Returns false for degenerate input: fewer
// than 3 points (2 for kRotation), collinear/coincident points, or mismatched
// sizes.
bool EstimateAlignment(AlignmentModel model,
                       const std::vector<Eigen::Vector3d>& src,
                       const std::vector<Eigen::Vector3d>& dst,
                       const std::vector<double>& weights, Sim3d* dst_from_src);

struct RansacAlignmentOptions {
  // Inlier threshold on |dst - T * src| (units of dst).
  double max_error = 0.05;
  double confidence = 0.999;
  double min_inlier_ratio = 0.2;
  int max_num_trials = 1000;
  int min_num_trials = 20;
  uint64_t random_seed = 0;
  void Check() const;
};

struct RansacAlignmentResult {
  bool success = false;
  Sim3d dst_from_src;
  std::vector<char> inlier_mask;
  size_t num_inliers = 0;
  int num_trials = 0;
  double rmse = 0.0;  // Over inliers, after the final refit.
};

// Minimal-sample RANSAC, then a least-squares refit on all inliers (iterated
// until the inlier set stops changing).
RansacAlignmentResult EstimateAlignmentRansac(
    AlignmentModel model, const std::vector<Eigen::Vector3d>& src,
    const std::vector<Eigen::Vector3d>& dst,
    const RansacAlignmentOptions& options);

}  // namespace dcslam
