// Two-view geometry of the downward monocular documentation camera:
// ORB-SLAM2's monocular initializer (Initializer::Initialize: homography and
// fundamental RANSAC on the same samples, model selection, reconstruction
// checked by triangulation), the relative geometry stored in COLMAP's
// two_view_geometries table, and the linear triangulation shared with the
// SLAM.
//
// Conventions: pixels are undistorted and in COLMAP's convention (centre of
// the top-left pixel at (0.5, 0.5)); cx, cy of TwoViewCamera are in that
// same convention, so K = [fx 0 cx; 0 fy cy; 0 0 1] is used as given (no
// half-pixel shift). Normalized coordinates are ((u - cx) / fx,
// (v - cy) / fy). Pixel models map view 1 to view 2: x2 ~ H x1,
// x2^T F x1 = 0, and E (normalized) = [t]x R of cam2_from_cam1 with t of unit
// norm, so F ~ K2^-T E K1^-1.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"

namespace dcslam {

struct TwoViewOptions {
  // Keypoint noise at level 0 (ORB-SLAM: 1); strictly the noise of a
  // match's displacement, see InitializeTwoView.
  double sigma_px = 1.0;
  int max_iterations = 200;  // RANSAC iterations for H and F each
  double min_parallax_deg = 1.0;
  // A reconstruction needs max(min_triangulated,
  // min_triangulated_fraction * model inliers) well-triangulated matches.
  int min_triangulated = 50;
  double min_triangulated_fraction = 0.9;
  // Choose H when RH = SH / (SH + SF) > this (ORB-SLAM2: 0.40).
  double homography_ratio_threshold = 0.40;
  uint64_t random_seed = 0;
  // An expected motion (e.g. from another sensor) that settles ties: when
  // the winner is ambiguous, the candidates farther from the prior than
  // these angles are discarded and the choice is made again, so a planar
  // scene's two homography motions no longer tie. A clear winner outside
  // the bounds fails ("disagrees with the prior"). Only the translation
  // direction is compared.
  std::optional<Rigid3d> motion_prior;
  double max_prior_rotation_deg = 5.0;
  double max_prior_direction_deg = 30.0;
  void Check() const;
};

// Undistorted pinhole in COLMAP's pixel convention.
struct TwoViewCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct TwoViewResult {
  bool success = false;
  // The selected model; also set when the reconstruction from it fails.
  enum class Model { kNone, kHomography, kFundamental } model = Model::kNone;
  // RANSAC scores of the best homography and fundamental matrix.
  double score_h = 0, score_f = 0;
  Rigid3d cam2_from_cam1;  // unit-norm translation (monocular scale is free)
  // Per match, in the cam1 frame and the scale of the unit baseline; valid
  // where triangulated[i], zero elsewhere.
  std::vector<Eigen::Vector3d> points;
  // Per match: inlier of the chosen model, positive depth in both views,
  // reprojection error below 2 sigma in both, parallax >= 0.36 deg (ORB-SLAM's
  // cos < 0.99998).
  std::vector<char> triangulated;
  // Per match, of the chosen model (for F: of the optimized motion).
  std::vector<char> inliers;
  int num_triangulated = 0;
  // Median parallax of the chosen motion's good points (ORB-SLAM2 takes the
  // 51st largest; the median does not depend on the number of matches).
  double parallax_deg = 0;
  // Empty on success; otherwise starts with one of "too few matches",
  // "too few inliers", "too few triangulated", "low parallax" (also a pure
  // rotation), "ambiguous", followed by ": " and numbers for reports.
  std::string failure;
  // Best RANSAC models in pixels (unit Frobenius norm; zero if RANSAC found
  // none); E = [t]x R of the returned motion (zero on failure).
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
};

// ORB-SLAM2 Initializer::Initialize on matched pixels points1[i] <->
// points2[i] of one camera:
//  1. H and F RANSAC on the same 8-point sample sets (std::mt19937_64 seeded
//     by options.random_seed), scored by ScoreHomography / ScoreFundamental;
//     the best of each is refit on its inliers by least squares while that
//     raises its score. H is chosen if SH / (SH + SF) >
//     homography_ratio_threshold.
//  2. H: its 8 motions (DecomposeHomography) are the candidates.
//     F: E = K^T F K is not essential and on near-planar ground the 8-point
//     F is nearly degenerate, so (beyond ORB-SLAM2) the motion of E and the
//     two best H motions seed a local optimization on the essential manifold
//     (Sampson refit of the inliers, rescore with the F score); the best
//     score wins and its 4 decompositions are the candidates. Without it,
//     0.1 m of relief at 1.5 m gave up to 4 deg rotation errors.
//  3. Each candidate is checked by triangulating the model inliers; a point
//     counts as good if it reprojects within 2 sigma in both views and has
//     positive depth in both (low-parallax points are exempt from the depth
//     test, as in ORB-SLAM2). The best must have max(min_triangulated,
//     min_triangulated_fraction * inliers) good points, median parallax >=
//     min_parallax_deg, and be a clear winner: the best candidate that is
//     not within 1 deg / 5 deg of it has at most 0.75 (H) / 0.7 (F) of its
//     good points.
// sigma_px should be the std of a match's relative displacement (both
// keypoints' noise combined, s sqrt(2) for noise s in each image): on a
// planar scene SH / (SH + SF) is ~0.45 when it matches the noise, 0.39-0.42
// when each keypoint has noise sigma_px (7% of our synthetic runs chose F)
// and ~0.35 at twice sigma_px (always F, which then mostly fails).
// Too few matches or any rejection return success = false with a reason;
// malformed input (sizes differ, non-finite values, bad camera or options)
// throws dcslam::Error. Deterministic for a seed; single-threaded.
TwoViewResult InitializeTwoView(const TwoViewCamera& camera,
                                const std::vector<Eigen::Vector2d>& points1,
                                const std::vector<Eigen::Vector2d>& points2,
                                const TwoViewOptions& options);

// For COLMAP's two_view_geometries (config CALIBRATED) from known poses:
// cam2_from_cam1 = cam2_from_world * cam1_from_world^-1 (metric, as given),
// E = [t/|t|]x R (COLMAP's EssentialMatrixFromPose), F = K2^-T E K1^-1
// scaled to unit Frobenius norm, and the matches whose Sampson error in
// pixels is below max_error_px (squared error < max_error_px^2, as COLMAP
// compares). Throws dcslam::Error if the camera centres coincide.
struct RelativeGeometry {
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Rigid3d cam2_from_cam1;
  std::vector<char> inliers;
  int num_inliers = 0;
};
RelativeGeometry GeometryFromPoses(const TwoViewCamera& camera1,
                                   const TwoViewCamera& camera2,
                                   const Rigid3d& cam1_from_world,
                                   const Rigid3d& cam2_from_world,
                                   const std::vector<Eigen::Vector2d>& points1,
                                   const std::vector<Eigen::Vector2d>& points2,
                                   double max_error_px);

// Linear (DLT, homogeneous) triangulation from normalized coordinates.
// Returns false, leaving *point_world unchanged, if the point is at
// infinity or not finite, or its depth is <= 0 in either view.
bool TriangulatePoint(const Rigid3d& cam1_from_world,
                      const Rigid3d& cam2_from_world,
                      const Eigen::Vector2d& normalized1,
                      const Eigen::Vector2d& normalized2,
                      Eigen::Vector3d* point_world);

}  // namespace dcslam
