// AprilTag detection (libapriltag 3.3) and the family bitmaps the survey
// simulator renders, with one geometry contract between the two:
//
// Bitmap coordinates: continuous, x = column, y = row, the bitmap's top-left
// corner at (0, 0), one cell = 1 unit (cell (r, c) covers [c, c+1) x [r, r+1)).
// Detection corners 0..3 lie on the square of side width_at_border centred in
// the bitmap (AprilTagCornersInBitmap): for classic families (tag36h11, ...)
// the outer edge of the black border, for reversed-border families
// (tagStandard*, tagCircle*, tagCustom48h12) the outer edge of the white
// border ring. Order (measured, independent of the tag's in-plane rotation):
// 0 = bottom-left, 1 = bottom-right, 2 = top-right, 3 = top-left of the
// upright bitmap, i.e. counter-clockwise as seen on screen (y down).
//
// Physical size: tag_size_m is the side of that square, as libapriltag's
// pose estimation uses it; the full printed bitmap is
// tag_size_m * total_width / width_at_border wide.
//
// Tag frame (libapriltag's apriltag_pose convention): origin at the tag
// centre, x along bitmap columns, y along bitmap rows, z = x cross y points
// into the tag, so the printed face is seen from -z. A mirrored image (e.g.
// bitmap rows mapped to world +Y on z-up ground seen from above) does not
// decode. For a tag lying face-up on z-up ground with bitmap columns along
// world +X: world_from_tag.rotation = diag(1, -1, -1).
//
// Pixels: COLMAP's convention, the top-left pixel's centre is (0.5, 0.5).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace dcslam {

// The libapriltag 3.3 families this wrapper supports, e.g. "tag36h11".
std::vector<std::string> SupportedAprilTagFamilies();

struct AprilTagDetectorOptions {
  std::string family = "tag36h11";
  // Quads are found on an image decimated by this factor (1, 1.5 or an
  // integer >= 2); the payload is decoded and, with refine_edges, the edges
  // are refined at full resolution.
  double quad_decimate = 2.0;
  // Gaussian blur (> 0) or sharpening (< 0) of the quad image, in pixels.
  double quad_sigma = 0.0;
  // libapriltag worker threads used inside one Detect call.
  int num_threads = 1;
  bool refine_edges = true;
  // DC-SLAM's own edge re-fit after libapriltag's (apriltag_refine.h): on
  // the test renders, mean / max corner error 0.002 / 0.03 px instead of
  // libapriltag's 0.07 / 0.28 px; falls back to libapriltag's corners.
  bool subpixel_refine = true;
  // The re-fit locates edges in linear light, decoding the image as sRGB
  // (as cameras' JPEGs and the simulator's images are encoded). Off: in
  // grey levels, for linear images.
  bool srgb_input = true;
  double decode_sharpening = 0.25;
  // Corrected bits accepted, in [0, 2]. The decode table grows with it;
  // families whose table would exceed 256 MiB are refused (e.g. the 48-52
  // bit families need max_hamming <= 1).
  int max_hamming = 1;
  // Detections below this libapriltag decision margin are dropped. The
  // margin scales with contrast: tags rendered with 210 grey levels between
  // black and white score 175-195 at 40-400 px; blank, noise and random
  // block images gave no candidates at all, even unfiltered.
  double min_decision_margin = 20.0;

  // Throws dcslam::Error naming the offending option (an unknown family
  // lists the supported ones).
  void Check() const;
};

struct AprilTagDetection {
  int id = -1;
  int hamming = 0;  // Corrected bits.
  double decision_margin = 0.0;
  // COLMAP pixel coordinates. center is the image of the tag centre under
  // the fitted homography (not the mean of the corners).
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  // See the header comment for which physical corner each one is.
  std::array<Eigen::Vector2d, 4> corners;
  // True if subpixel_refine succeeded (else libapriltag's corners).
  bool subpixel_refined = false;
};

// Owns a libapriltag detector and its family instance (libapriltag keeps the
// decode table inside the family, so families are never shared).
// Thread safety: libapriltag's detector is not reentrant (Detect reuses its
// worker pool, time profile and counters), so Detect serialises concurrent
// calls on one detector with an internal mutex. For parallel detection use
// one detector per thread, or num_threads > 1.
class AprilTagDetector {
 public:
  explicit AprilTagDetector(
      const AprilTagDetectorOptions& options = AprilTagDetectorOptions());
  ~AprilTagDetector();
  AprilTagDetector(AprilTagDetector&&) noexcept;
  AprilTagDetector& operator=(AprilTagDetector&&) noexcept;
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  // gray8 must be a non-empty CV_8UC1 image (any step, e.g. an ROI).
  // Returns detections with decision_margin >= min_decision_margin, sorted
  // by id (ties by centre x, then y).
  std::vector<AprilTagDetection> Detect(const cv::Mat& gray8) const;

  const AprilTagDetectorOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// COLMAP coordinates = libapriltag coordinates + this offset. Measured on
// area-sampled renders with exactly known geometry (apriltag_detector_test,
// PixelConventionMeasured: 120 tags of 40-400 px, decimate 1 and 2, sharp
// and blurred): libapriltag 3.3 with refine_edges already reports COLMAP's
// convention, mean offset below 0.01 px in x and y, as its code suggests
// (pixel k covers [k, k+1) in refine_edges and the quad fit). The +0.5 px
// in the issue is what one gets by reading these corners as OpenCV
// coordinates. Without refine_edges libapriltag's quads are biased by about
// -0.14 px (decimate 2) and off by up to ~1 px; that is not corrected here.
constexpr double kColmapFromAprilTagPixelOffset = 0.0;

struct AprilTagFamilyInfo {
  int total_width = 0;      // Bitmap side in cells, white border included.
  int width_at_border = 0;  // Side of the detection-corner square in cells.
  bool reversed_border = false;
  int num_codes = 0;  // Valid ids are [0, num_codes).
};

// The functions below build the family on each call (cheap, but call them
// once per tag rather than per pixel). Unknown family or id: dcslam::Error.
AprilTagFamilyInfo GetFamilyInfo(const std::string& family);

// libapriltag's own image of tag `id` (apriltag_to_image): CV_8UC1,
// total_width x total_width, 0 black / 255 white.
cv::Mat AprilTagBitmap(const std::string& family, int id);

// Positions of detection corners 0..3 in bitmap coordinates.
std::array<Eigen::Vector2d, 4> AprilTagCornersInBitmap(
    const std::string& family);

// The tag frame's corners 0..3 (z = 0): (-s/2, s/2), (s/2, s/2),
// (s/2, -s/2), (-s/2, -s/2) with s = tag_size_m.
std::array<Eigen::Vector3d, 4> AprilTagCornersInTagFrame(double tag_size_m);

// Maps a point of the tag plane (tag frame x, y in metres) to bitmap
// coordinates, for rendering by inverse mapping; points outside
// [0, total_width)^2 are off the printed tag.
Eigen::Vector2d TagPlaneToBitmap(const AprilTagFamilyInfo& info,
                                 double tag_size_m,
                                 const Eigen::Vector2d& tag_xy);

}  // namespace dcslam
