// Building blocks of the monocular two-view initializer: normalized DLT
// homography, normalized 8-point fundamental matrix, ORB-SLAM2's symmetric
// chi2 scores, and the motion hypotheses of a homography (Faugeras) or an
// essential matrix. Pixel models map view 1 to view 2: x2 ~ H x1 and
// x2^T F x1 = 0; rotations/translations are cam2_from_cam1.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"

namespace dcslam {

// ORB-SLAM2's chi2 thresholds (95%): 2 dof for a point transfer, 1 dof for
// a point-to-line distance; the F score uses the 2-dof value as its ceiling
// so that H and F scores are comparable.
constexpr double kChi2TwoDof = 5.991;
constexpr double kChi2OneDof = 3.841;

// Homography from >= 4 correspondences points1[i] <-> points2[i] over
// `indices`, by DLT on Hartley-normalized points (algebraic least squares
// when more than 4). Returns false for degenerate input (coincident points,
// non-finite result). H is scaled to unit Frobenius norm.
bool EstimateHomography(const std::vector<Eigen::Vector2d>& points1,
                        const std::vector<Eigen::Vector2d>& points2,
                        const std::vector<int>& indices, Eigen::Matrix3d* H);

// Fundamental matrix from >= 8 correspondences over `indices` (normalized
// 8-point, rank 2 enforced, unit Frobenius norm). Returns false when
// degenerate.
bool EstimateFundamental(const std::vector<Eigen::Vector2d>& points1,
                         const std::vector<Eigen::Vector2d>& points2,
                         const std::vector<int>& indices, Eigen::Matrix3d* F);

// ORB-SLAM2 CheckHomography/CheckFundamental: for every pair and both
// directions, chi2 = (pixel error / sigma)^2 (transfer error for H, distance
// to the epipolar line for F). A pair is an inlier if both sides pass the
// threshold (H: 5.991; F: 3.841); each passing side adds 5.991 - chi2 to
// the score. `inliers` (optional) is resized and filled. Scoring stops early
// (complete = false, partial sums) once the score can no longer reach
// give_up_below, which lets RANSAC drop hopeless models without changing
// its result.
struct ModelScore {
  double score = 0;
  int num_inliers = 0;
  bool complete = true;
};
ModelScore ScoreHomography(
    const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& points1,
    const std::vector<Eigen::Vector2d>& points2, double sigma_px,
    std::vector<char>* inliers,
    double give_up_below = -std::numeric_limits<double>::infinity());
ModelScore ScoreFundamental(
    const Eigen::Matrix3d& F, const std::vector<Eigen::Vector2d>& points1,
    const std::vector<Eigen::Vector2d>& points2, double sigma_px,
    std::vector<char>* inliers,
    double give_up_below = -std::numeric_limits<double>::infinity());

// The 8 motions (unit translation) of a calibrated homography
// A = K2^-1 H K1 (any scale), after Faugeras & Lustman (1988) as ORB-SLAM2
// ReconstructH enumerates them; normals (optional) gets the plane normal in
// cam1 of each. Identical motions (translation along the plane normal: two
// equal singular values) are listed once. Empty when all three singular
// values coincide (relative 1e-5): a rotation, no plane.
std::vector<Rigid3d> DecomposeHomography(const Eigen::Matrix3d& A,
                                         std::vector<Eigen::Vector3d>* normals);

// The 4 motions (unit translation) of an essential matrix: R in
// {U W V^T, U W^T V^T}, t = +-U.col(2).
std::vector<Rigid3d> DecomposeEssential(const Eigen::Matrix3d& E);

// E = [t/|t|]x R of cam2_from_cam1 (zero if the translation is zero).
Eigen::Matrix3d EssentialFromPose(const Rigid3d& cam2_from_cam1);

// Levenberg-Marquardt refinement of a relative pose (5 dof: rotation and
// translation direction) minimizing the squared Sampson errors in pixels of
// the matches `indices` under F = K2^-T [t]x R K1^-1, from a close initial
// pose (e.g. the decomposition of a least-squares F, which the algebraic
// 8-point error biases). Cheirality is not considered; the translation of
// the result has unit norm.
Rigid3d RefineRelativePose(const Eigen::Matrix3d& K1, const Eigen::Matrix3d& K2,
                           const std::vector<Eigen::Vector2d>& points1,
                           const std::vector<Eigen::Vector2d>& points2,
                           const std::vector<int>& indices,
                           const Rigid3d& cam2_from_cam1,
                           int max_iterations = 10);

// First-order geometric (Sampson) error of x2^T F x1 = 0, squared, in the
// units of the coordinates (pixels^2 for a pixel F).
double SampsonErrorSquared(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1,
                           const Eigen::Vector2d& x2);

}  // namespace dcslam
