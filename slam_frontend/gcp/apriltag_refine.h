// Sub-pixel refinement of AprilTag corners, applied after libapriltag's own
// refine_edges, whose truncating pixel lookups leave corner errors of up to
// ~0.3 px on sharp renders (apriltag_detector_test, PixelConventionMeasured
// vs CornerAccuracy).
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

namespace dcslam {

// Re-fits the four edges of the square with corners `corners` (COLMAP pixel
// coordinates, in libapriltag's order) to the centroid of the intensity
// derivative across each edge, sampled by bilinear interpolation, and
// intersects them. The centroid of a step's derivative is its location for
// any symmetric blur and exact for box-filtered pixels, so the result is
// unbiased. `width_at_border` (cells per side) bounds the search so that it
// stays within one cell of the edge; reversed_border says the square is light
// inside (reversed-border families). Returns false and leaves `corners`
// untouched if an edge is too short, too faint or the corners would move by
// more than the search range.
//
// `to_linear` (256 entries, or nullptr for the identity) maps grey levels
// to linear light before sampling. Cameras blur in linear light and then
// encode (sRGB), which moves the derivative's centroid towards the dark
// side: on the simulator's blurred sRGB images tags came out 0.74% small
// (0.36 px per corner) without it.
bool RefineAprilTagCorners(const cv::Mat& gray8, int width_at_border,
                           bool reversed_border,
                           std::array<Eigen::Vector2d, 4>* corners,
                           const std::array<double, 256>* to_linear = nullptr);

// sRGB decoding scaled to [0, 255]: grey level -> linear light.
const std::array<double, 256>& SrgbToLinearTable();

// Intersection of the quadrilateral's diagonals 0-2 and 1-3: the image of
// the square's centre under any homography.
Eigen::Vector2d QuadCenter(const std::array<Eigen::Vector2d, 4>& corners);

}  // namespace dcslam
