// Exact synthetic AprilTag renders for the detector tests (include only
// from *_test.cc).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "slam_frontend/gcp/apriltag_detector.h"

// Own namespace: the simulator has its own TagPlacement and RenderOptions.
namespace dcslam {
namespace apriltag_test {

// A tag bitmap placed in the image by image_from_bitmap (bitmap
// coordinates -> COLMAP pixel coordinates).
struct TagPlacement {
  int id = 0;
  cv::Mat bitmap;
  Eigen::Matrix3d image_from_bitmap;
};

struct RenderOptions {
  double background = 120;
  double black = 20;
  double white = 230;
  double blur_sigma = 0.0;   // Gaussian, pixels.
  double noise_sigma = 0.0;  // Grey levels.
  // As a camera: the levels above are sRGB-encoded; area sampling and blur
  // happen in linear light, then the image is encoded. Off: linear levels.
  bool srgb = true;
  uint64_t seed = 1;
};

// sRGB encoding / decoding on [0, 255].
inline double SrgbToLinear(double v) {
  const double c = v / 255.0;
  return 255.0 *
         (c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}
inline double LinearToSrgb(double v) {
  const double c = std::clamp(v / 255.0, 0.0, 1.0);
  return 255.0 *
         (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055);
}

inline Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& h,
                                       const Eigen::Vector2d& p) {
  return (h * p.homogeneous()).hnormalized();
}

// Adds the tag to `image` (CV_64FC1) by area sampling with 8x8 supersamples:
// pixel (r, c) covers [c, c+1) x [r, r+1) in COLMAP coordinates and bitmap
// cell (i, j) covers [j, j+1) x [i, i+1), so the geometry is exact up to
// 1/64 grey-level steps.
inline void RenderTag(const TagPlacement& tag, const RenderOptions& options,
                      cv::Mat* image) {
  constexpr int kSub = 8;
  const Eigen::Matrix3d bitmap_from_image = tag.image_from_bitmap.inverse();
  const int n = tag.bitmap.cols;
  double x0 = image->cols, y0 = image->rows, x1 = 0, y1 = 0;
  for (const Eigen::Vector2d& b :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(n, 0), Eigen::Vector2d(n, n),
        Eigen::Vector2d(0, n)}) {
    const Eigen::Vector2d p = ApplyHomography(tag.image_from_bitmap, b);
    x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  }
  auto cell_value = [&](const Eigen::Vector2i& cell, double outside) {
    if (cell.minCoeff() < 0 || cell.maxCoeff() >= n) return outside;
    return tag.bitmap.at<uint8_t>(cell.y(), cell.x()) > 127 ? options.white
                                                            : options.black;
  };
  auto cell_at = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = ApplyHomography(bitmap_from_image, p);
    return Eigen::Vector2i(static_cast<int>(std::floor(q.x())),
                           static_cast<int>(std::floor(q.y())));
  };
  const int r0 = std::max(0, static_cast<int>(y0) - 1);
  const int r1 = std::min(image->rows, static_cast<int>(y1) + 2);
  const int c0 = std::max(0, static_cast<int>(x0) - 1);
  const int c1 = std::min(image->cols, static_cast<int>(x1) + 2);
  for (int r = r0; r < r1; ++r) {
    for (int c = c0; c < c1; ++c) {
      double& v = image->at<double>(r, c);
      // A pixel whose corners all lie in one cell lies wholly in it: the
      // pixel's image is convex, as are cells.
      std::array<Eigen::Vector2i, 4> cells;
      for (int k = 0; k < 4; ++k) {
        cells[k] = cell_at(Eigen::Vector2d(c + (k & 1), r + (k >> 1)));
      }
      if (std::all_of(
              cells.begin(), cells.end(),
              [&](const Eigen::Vector2i& x) { return x == cells[0]; })) {
        v = cell_value(cells[0], v);
        continue;
      }
      double sum = 0;
      for (int i = 0; i < kSub; ++i) {
        for (int j = 0; j < kSub; ++j) {
          sum += cell_value(cell_at(Eigen::Vector2d(c + (j + 0.5) / kSub,
                                                    r + (i + 0.5) / kSub)),
                            v);
        }
      }
      v = sum / (kSub * kSub);
    }
  }
}

// The tags on a uniform background, then blur, noise and rounding to 8 bit.
inline cv::Mat Render(int width, int height,
                      const std::vector<TagPlacement>& tags,
                      const RenderOptions& options) {
  RenderOptions linear = options;
  if (options.srgb) {
    linear.background = SrgbToLinear(options.background);
    linear.black = SrgbToLinear(options.black);
    linear.white = SrgbToLinear(options.white);
  }
  cv::Mat image(height, width, CV_64FC1, cv::Scalar(linear.background));
  for (const TagPlacement& tag : tags) RenderTag(tag, linear, &image);
  if (options.blur_sigma > 0) {
    cv::GaussianBlur(image, image, cv::Size(0, 0), options.blur_sigma);
  }
  if (options.srgb) {
    for (auto it = image.begin<double>(); it != image.end<double>(); ++it) {
      *it = LinearToSrgb(*it);
    }
  }
  if (options.noise_sigma > 0) {
    std::mt19937_64 rng(options.seed);
    std::normal_distribution<double> noise(0.0, options.noise_sigma);
    for (auto it = image.begin<double>(); it != image.end<double>(); ++it) {
      *it += noise(rng);
    }
  }
  cv::Mat gray8;
  image.convertTo(gray8, CV_8UC1);  // Rounds and saturates.
  return gray8;
}

// Homography putting the bitmap's detection square (side width_at_border)
// at `center` with side ~size_px, rotated by angle_rad (clockwise on
// screen); each bitmap corner then moves by up to perspective * size_px.
// `mirror` flips the bitmap left-right.
inline Eigen::Matrix3d MakeHomography(const AprilTagFamilyInfo& info,
                                      const Eigen::Vector2d& center,
                                      double size_px, double angle_rad,
                                      double perspective, std::mt19937_64* rng,
                                      bool mirror = false) {
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  const double n = info.total_width;
  const double scale = size_px / info.width_at_border;
  const Eigen::Matrix2d rotation =
      Eigen::Rotation2Dd(angle_rad).toRotationMatrix();
  std::vector<cv::Point2f> from, to;
  for (const Eigen::Vector2d& b :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(n, 0), Eigen::Vector2d(n, n),
        Eigen::Vector2d(0, n)}) {
    Eigen::Vector2d d = scale * (b - Eigen::Vector2d::Constant(n / 2));
    if (mirror) d.x() = -d.x();
    Eigen::Vector2d p = center + rotation * d;
    p += perspective * size_px * Eigen::Vector2d(jitter(*rng), jitter(*rng));
    from.emplace_back(b.x(), b.y());
    to.emplace_back(p.x(), p.y());
  }
  const cv::Mat h = cv::getPerspectiveTransform(from, to, cv::DECOMP_LU);
  Eigen::Matrix3d result;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) result(r, c) = h.at<double>(r, c);
  }
  return result;
}

inline TagPlacement MakePlacement(const std::string& family, int id,
                                  const Eigen::Matrix3d& image_from_bitmap) {
  return TagPlacement{id, AprilTagBitmap(family, id), image_from_bitmap};
}

inline const AprilTagDetection* FindId(
    const std::vector<AprilTagDetection>& detections, int id) {
  for (const AprilTagDetection& detection : detections) {
    if (detection.id == id) return &detection;
  }
  return nullptr;
}

// Corner and centre errors of detections against the rendered truth.
struct ErrorStats {
  std::vector<double> corner_errors;
  // Corner error along the direction from the centre (> 0: outward).
  std::vector<double> radial_errors;
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();  // Raw - truth.
  double max_center_error = 0;
  double min_margin = 1e9;
  int missed = 0;
  int unrefined = 0;

  void Add(const std::string& family, const TagPlacement& tag,
           const std::vector<AprilTagDetection>& detections) {
    const AprilTagDetection* det = FindId(detections, tag.id);
    if (det == nullptr) {
      ++missed;
      return;
    }
    const auto bitmap_corners = AprilTagCornersInBitmap(family);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d truth =
          ApplyHomography(tag.image_from_bitmap, bitmap_corners[k]);
      // What libapriltag reported, before the convention offset.
      const Eigen::Vector2d raw =
          det->corners[k] -
          Eigen::Vector2d::Constant(kColmapFromAprilTagPixelOffset);
      offset_sum += raw - truth;
      corner_errors.push_back((det->corners[k] - truth).norm());
    }
    const Eigen::Vector2d center =
        ApplyHomography(tag.image_from_bitmap,
                        Eigen::Vector2d::Constant(0.5 * tag.bitmap.cols));
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d truth =
          ApplyHomography(tag.image_from_bitmap, bitmap_corners[k]);
      radial_errors.push_back(
          (det->corners[k] - truth).dot((truth - center).normalized()));
    }
    max_center_error =
        std::max(max_center_error, (det->center - center).norm());
    min_margin = std::min(min_margin, det->decision_margin);
    if (!det->subpixel_refined) ++unrefined;
  }
  int NumTags() const { return static_cast<int>(corner_errors.size() / 4); }
  double Mean() const {
    double sum = 0;
    for (double e : corner_errors) sum += e;
    return corner_errors.empty() ? 0 : sum / corner_errors.size();
  }
  double Max() const {
    return corner_errors.empty()
               ? 0
               : *std::max_element(corner_errors.begin(), corner_errors.end());
  }
  Eigen::Vector2d MeanRawOffset() const {
    return offset_sum / std::max<size_t>(1, corner_errors.size());
  }
  void Print(const std::string& label) const {
    std::cout << label << ": " << NumTags() << " tags, corner error mean "
              << Mean() << " max " << Max() << " px, centre max "
              << max_center_error << " px, mean raw offset ("
              << MeanRawOffset().x() << ", " << MeanRawOffset().y()
              << ") px, min margin " << min_margin << ", missed " << missed
              << ", unrefined " << unrefined << std::endl;
  }
};

struct TrialOptions {
  int count = 40;
  double min_size = 40;  // Detection-square side, pixels.
  double max_size = 400;
  double perspective = 0.08;
  uint64_t seed = 1;
};

// Renders `count` random tags (log-uniform size, any rotation, random id),
// each alone in an image, detects them and checks that no wrong id appears.
inline ErrorStats RandomTrials(const AprilTagDetectorOptions& options,
                               const RenderOptions& render,
                               const TrialOptions& trials) {
  const AprilTagFamilyInfo info = GetFamilyInfo(options.family);
  std::mt19937_64 rng(trials.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const AprilTagDetector detector(options);
  ErrorStats stats;
  for (int t = 0; t < trials.count; ++t) {
    const double size =
        trials.min_size *
        std::pow(trials.max_size / trials.min_size, uniform(rng));
    // Room for the rotated bitmap plus perspective.
    const int side = std::max(
        128,
        static_cast<int>(1.7 * size * info.total_width / info.width_at_border) +
            16);
    const Eigen::Vector2d center(0.5 * side + 10 * (uniform(rng) - 0.5),
                                 0.5 * side + 10 * (uniform(rng) - 0.5));
    const int id = static_cast<int>(uniform(rng) * info.num_codes);
    const TagPlacement tag = MakePlacement(
        options.family, id,
        MakeHomography(info, center, size, 2 * M_PI * uniform(rng),
                       trials.perspective, &rng));
    RenderOptions r = render;
    r.seed = trials.seed * 1000 + t;
    const auto detections = detector.Detect(Render(side, side, {tag}, r));
    for (const AprilTagDetection& det : detections) EXPECT_EQ(det.id, id);
    stats.Add(options.family, tag, detections);
  }
  return stats;
}

}  // namespace apriltag_test
}  // namespace dcslam
