// The fragment linker (issue 6): after the fragment aligner has placed every
// documentation fragment in the localization world frame (a few cm apart
// from where it belongs), finds the landmarks that two fragments (groups)
// share and merges them, and registers untracked images by adding
// observations to their keypoints. On repetitive ground descriptors alias,
// so every match is guided and checked by geometry:
//  1. a voxel grid finds each image's potentially visible landmarks of
//     OTHER groups (the frustum between the depths of its own landmarks);
//  2. they are projected with the image's pose and matched to keypoints
//     within search_radius_px (Hamming distance, Lowe ratio, one-to-one);
//  3. per (image, other group) a RANSAC PnP pose (the image in that group's
//     frame) keeps the matches within max_reprojection_error_px, then a
//     guided search at guided_search_radius_px under that pose adds more;
//  4. group pairs with fewer than min_link_matches such matches are dropped;
//  5. a match whose keypoint observes a landmark of its own group votes to
//     merge the two; mutual-best votes merge (union of tracks, one
//     observation per image, the smaller reprojection error); the merged
//     landmark keeps the id, position and colour of the longest track (the
//     fragments' frames still differ by cm, so no mean); a keypoint without
//     a landmark gets an observation of the matched one.
// Image poses are left as they are (the bundle adjustment corrects them). A
// landmark's frame is the group with most of its observations. Linking a
// linked model again is harmless: a landmark already observed by an image's
// group is never a candidate for that image, and a keypoint observing a
// landmark of a group is never matched to that group again.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/types.h"

namespace dcslam {

// An image's database features: keypoints (>= 2 columns x, y in COLMAP
// pixels; the rows of its points2D) and 32-byte ORB descriptors (one row per
// keypoint, the layout of slam_database_rows.h).
struct LinkImageFeatures {
  FeatureKeypointsBlob keypoints;
  FeatureDescriptorsBlob descriptors;
};

struct FragmentLinkerOptions {
  // Voxel size of the landmark index.
  double grid_cell_size_m = 0.25;
  // An image looks for landmarks between the 5th and 95th percentile depth
  // of its own landmarks, widened by this factor each way; an image without
  // landmarks uses those of all images' observations, else the defaults.
  double depth_range_factor = 1.5;
  double default_min_depth_m = 0.3;
  double default_max_depth_m = 3.0;
  // Matching around a landmark's projection with the image's pose; must
  // cover the aligner's error: 5 cm and 0.5 deg at 1.2 m are ~45 px at
  // f = 900 (scale with the focal length). A bad clock-offset prior (25 cm)
  // needs ~250 px; geometry keeps such a radius precise, it only costs time
  // and some ratio-test losses.
  double search_radius_px = 100.0;
  int max_descriptor_distance = 50;  // ORB-SLAM's TH_LOW.
  double lowe_ratio = 0.8;           // best < ratio * second best.
  // Pose validation per (image, other group).
  double max_reprojection_error_px = 4.0;
  int min_pose_inliers = 15;
  // 500 find a 30%-inlier set 98% of the time; a unit that fails runs
  // them all, which dominates the linker's time.
  int ransac_iterations = 500;
  double ransac_confidence = 0.9999;
  // The estimated pose may differ from the image's by at most this much;
  // more means an aliased solution.
  double max_pose_shift_m = 0.5;
  double max_pose_rotation_deg = 5.0;
  // Second search under the validated pose (0: none).
  double guided_search_radius_px = 8.0;
  // Validated matches over a group pair's images needed to link it.
  int min_link_matches = 30;
  // Merge votes a landmark pair needs (and must be its strict best).
  int min_merge_votes = 1;
  // Observations an untracked image needs to count as registered.
  int min_registration_matches = 30;
  void Check() const;
};

struct LinkGroupPair {
  int64_t group1 = 0, group2 = 0;  // group1 < group2.
  int64_t num_images = 0;          // (image, group) poses that validated.
  int64_t num_matches = 0;         // Validated matches, both directions.
  bool linked = false;
};

struct FragmentLinkResult {
  int64_t num_images = 0;
  int64_t num_groups = 0;
  int64_t num_points3D_before = 0;
  int64_t num_points3D_after = 0;
  int64_t num_observations_before = 0;
  int64_t num_observations_after = 0;
  // (image, other group) units: with enough candidates for a pose, and
  // those whose pose validated.
  int64_t num_units_tried = 0;
  int64_t num_units_validated = 0;
  int64_t num_units_rejected_shift = 0;  // Pose too far from the image's.
  int64_t num_candidate_matches = 0;     // Descriptor matches, first search.
  // Landmarks too far (~260 km at 0.25 m cells) from the median to index:
  // diverged ones, never matched.
  int64_t num_landmarks_not_indexed = 0;
  int64_t num_validated_matches = 0;  // After the pose and pair checks.
  // Group pairs with a tried unit; linked ones have >= min_link_matches.
  std::vector<LinkGroupPair> group_pairs;
  int64_t num_pairs_linked = 0;
  int64_t num_merge_votes = 0;
  int64_t num_merges = 0;          // Landmarks merged into another.
  int64_t num_merges_refused = 0;  // Ambiguous or same-group unions.
  int64_t num_observations_added = 0;
  int64_t num_observations_dropped = 0;  // Second observation in an image.
  // Images without observations before linking, and those of them that
  // now have >= min_registration_matches.
  std::vector<image_t> untracked_images;
  std::vector<image_t> registered_images;
  double time_index_s = 0, time_matching_s = 0, time_apply_s = 0,
         time_total_s = 0;
  Json ToJson() const;
};

// Links the groups of *model in place (ids of surviving points3D are
// kept). group_of_image and features must cover every model image (extra
// entries are ignored); features must match its points2D (rows, x, y).
// Throws dcslam::Error on bad input, leaving *model unchanged. The model
// is valid (Reconstruction::Validate) afterwards. Deterministic;
// single-threaded.
FragmentLinkResult LinkFragments(
    const std::map<image_t, int64_t>& group_of_image,
    const std::map<image_t, LinkImageFeatures>& features,
    const FragmentLinkerOptions& options, Reconstruction* model);

// The keypoints and descriptors of `image_ids` from the database. Throws
// dcslam::Error if an image has none or their row counts differ.
std::map<image_t, LinkImageFeatures> ReadLinkFeatures(
    const Database& database, const std::vector<image_t>& image_ids);

}  // namespace dcslam
