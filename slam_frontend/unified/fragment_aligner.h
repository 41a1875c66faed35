// fragment_aligner (paper Sec. "Unified map", extended): places every
// documentation fragment in the localization world frame.
//   Step 1: Sim3 by Horn's method (RANSAC over images, then least squares on
//     the inliers) from the fragment's camera centres to the centres the
//     trajectory predicts, X_l(t_i + offset) * T_dl.
//   Step 2: with step 1's scale kept, a rigid correction by Horn's method on
//     the poses augmented with points along their axes, so the fragment's
//     orientation follows the predicted camera orientations and not only the
//     shape of its path (a straight pass leaves the roll about it free). The
//     axis length is a fraction of the fragment's extent, so both kinds of
//     point weigh alike whatever the fragment's size (the authors' code
//     used one world unit).
// Fragments too short or too straight for a stable Sim3, and images the SLAM
// did not track, are placed from the trajectory alone (step 2 only, scale 1:
// the documentation mapper already made them metric).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "colmap_ext/geometry/sim3.h"
#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"
#include "slam_frontend/documentation/trajectory_prior.h"
#include "slam_frontend/unified/unified_inputs.h"

namespace dcslam {

struct FragmentAlignerOptions {
  // Fewer images with a predicted pose, or centres spread less than
  // min_sim3_extent_m: placed from the trajectory alone.
  int min_sim3_images = 5;
  double min_sim3_extent_m = 0.2;
  // RANSAC inlier bound on centre errors: the larger of the two.
  double max_center_error_m = 0.05;
  double max_center_error_fraction = 0.05;  // Of the fragment's extent.
  // Step 2's axis points: this fraction of the extent, at least the minimum.
  double axis_length_fraction = 0.1;
  double min_axis_length_m = 0.05;
  uint64_t random_seed = 0;
  void Check() const;
};

struct FragmentAlignment {
  int64_t fragment_id = 0;
  // "sim3" (steps 1 and 2), "trajectory" (step 2 only, scale 1) or
  // "unplaced" (no image has a trajectory pose: left out).
  std::string method;
  Sim3d world_from_fragment;
  int num_images = 0;
  int num_with_prior = 0;  // Images with a trajectory-predicted pose.
  int num_inliers = 0;     // Step 1 inliers (all images for "trajectory").
  double extent_m = 0;     // Largest distance of a predicted centre from
                           // their mean.
  // Over the inliers: centre and orientation differences to the predicted
  // poses, before (fragment as mapped) and after alignment.
  double center_rmse_before_m = 0;
  double center_rmse_m = 0;
  double rotation_rmse_before_deg = 0;
  double rotation_rmse_deg = 0;
  Json ToJson() const;
};

// One fragment's world_from_fragment. `world_from_doc` holds the predicted
// pose of every image that has one (images without are ignored).
FragmentAlignment AlignFragment(
    const Reconstruction& fragment,
    const std::map<image_t, Rigid3d>& world_from_doc,
    const FragmentAlignerOptions& options);

struct AlignedModel {
  // Every placed fragment and untracked image in the world frame; points
  // renumbered; untracked images have all their keypoints as points2D and
  // no 3D points.
  Reconstruction model;
  std::vector<FragmentAlignment> fragments;
  std::vector<image_t> untracked_placed;
  std::vector<image_t> unplaced;  // No trajectory pose (left out).
  Json ToJson() const;
};

// Predicted world_from_cam2 of every documentation image with a trajectory
// pose at its time.
std::map<image_t, Rigid3d> PredictedPoses(const UnifiedInputs& inputs);

// `keypoints`: database keypoints of the untracked images (others unused).
AlignedModel AlignFragments(
    const std::map<int64_t, Reconstruction>& fragments,
    const UnifiedInputs& inputs,
    const std::map<image_t, FeatureKeypointsBlob>& keypoints,
    const FragmentAlignerOptions& options);

}  // namespace dcslam
