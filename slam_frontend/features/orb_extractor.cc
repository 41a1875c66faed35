#include "slam_frontend/features/orb_extractor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/util/check.h"
#include "slam_frontend/features/keypoint_distribution.h"
#include "slam_frontend/features/orb_pattern.h"

namespace dcslam {
namespace {

constexpr int kPatchRadius = kOrbPatternRadius;  // 31 x 31 patch.
constexpr int kFastRing = 3;                     // Bresenham circle radius.

// Half-widths of the rows of the disc u^2 + v^2 <= 15^2: the same point set
// after any 90-degree rotation, so the orientation is exactly equivariant.
using DiscHalfWidths = std::array<int, kPatchRadius + 1>;
constexpr DiscHalfWidths MakeDiscHalfWidths() {
  DiscHalfWidths widths = {};
  for (int v = 0; v <= kPatchRadius; ++v) {
    int u = 0;
    while ((u + 1) * (u + 1) + v * v <= kPatchRadius * kPatchRadius) ++u;
    widths[v] = u;
  }
  return widths;
}
constexpr DiscHalfWidths kDisc = MakeDiscHalfWidths();

// Orientation of the intensity centroid of the disc around (x, y).
float IntensityCentroidAngleDeg(const cv::Mat& image, int x, int y) {
  const DiscHalfWidths& widths = kDisc;
  const uchar* center = image.ptr<uchar>(y) + x;
  const ptrdiff_t step = image.step1();
  int m10 = 0, m01 = 0;
  for (int u = -widths[0]; u <= widths[0]; ++u) m10 += u * center[u];
  for (int v = 1; v <= kPatchRadius; ++v) {
    const uchar* below = center + v * step;
    const uchar* above = center - v * step;
    int row_sum = 0, row_diff = 0;
    for (int u = -widths[v]; u <= widths[v]; ++u) {
      const int a = below[u], b = above[u];
      row_sum += u * (a + b);
      row_diff += a - b;
    }
    m10 += row_sum;
    m01 += v * row_diff;
  }
  float angle = static_cast<float>(std::atan2(m01, m10) * (180.0 / M_PI));
  if (angle < 0.f) angle += 360.f;
  return angle >= 360.f ? 0.f : angle;
}

// The pattern as float coordinates, structure of arrays: entries 0..255 are
// the first points of the pairs, 256..511 the second ones.
struct BriefTable {
  std::array<float, 512> x, y;
};
const BriefTable& DefaultBriefTable() {
  static const BriefTable table = [] {
    BriefTable t;
    const OrbPattern& pattern = DefaultOrbPattern();
    for (int i = 0; i < 256; ++i) {
      t.x[i] = pattern[i].x1;
      t.y[i] = pattern[i].y1;
      t.x[i + 256] = pattern[i].x2;
      t.y[i + 256] = pattern[i].y2;
    }
    return t;
  }();
  return table;
}

// Steered BRIEF on the blurred level image: bit i = I(R p1_i) < I(R p2_i).
// The rotated offsets are computed in one branch-free (vectorizable) pass.
OrbDescriptor SteeredBrief(const cv::Mat& blurred, int x, int y,
                           float angle_deg, const BriefTable& table) {
  const float angle = angle_deg * static_cast<float>(M_PI / 180.0);
  const float c = std::cos(angle), s = std::sin(angle);
  const int step = static_cast<int>(blurred.step1());
  std::array<int, 512> offset;
  for (int i = 0; i < 512; ++i) {
    const float rx = c * table.x[i] - s * table.y[i];
    const float ry = s * table.x[i] + c * table.y[i];
    // Round half away from zero; the same on both images of a match.
    const int ix = static_cast<int>(rx + std::copysign(0.5f, rx));
    const int iy = static_cast<int>(ry + std::copysign(0.5f, ry));
    offset[i] = iy * step + ix;
  }
  const uchar* center = blurred.ptr<uchar>(y) + x;
  OrbDescriptor d;
  for (int w = 0; w < 4; ++w) {
    uint64_t word = 0;
    for (int b = 0; b < 64; ++b) {
      const int i = 64 * w + b;
      word |= uint64_t{center[offset[i]] < center[offset[i + 256]]} << b;
    }
    d[w] = word;
  }
  return d;
}

// FAST corners of one level inside the detection area, ORB-SLAM style: the
// area is cut into cells, and cells without a corner at the initial
// threshold are searched again at the minimum threshold.
class LevelDetector {
 public:
  LevelDetector(const cv::Mat& image, const OrbExtractorOptions& options)
      : image_(image), o_(options) {
    const int e = o_.edge_threshold_px;
    area_ = cv::Rect(e, e, image.cols - 2 * e, image.rows - 2 * e);
    fast_roi_ =
        cv::Rect(area_.x - kFastRing, area_.y - kFastRing,
                 area_.width + 2 * kFastRing, area_.height + 2 * kFastRing);
  }
  bool empty() const { return area_.width <= 0 || area_.height <= 0; }
  const cv::Rect& area() const { return area_; }

  std::vector<cv::KeyPoint> Detect() const {
    std::vector<cv::KeyPoint> corners =
        Fast(fast_roi_, o_.initial_fast_threshold, area_);
    if (o_.min_fast_threshold >= o_.initial_fast_threshold) return corners;
    const int ncols = std::max(1, area_.width / o_.cell_size_px);
    const int nrows = std::max(1, area_.height / o_.cell_size_px);
    std::vector<int> count(ncols * nrows, 0);
    for (const cv::KeyPoint& kp : corners) ++count[CellOf(kp, ncols, nrows)];
    const int num_empty =
        static_cast<int>(std::count(count.begin(), count.end(), 0));
    if (num_empty == 0) return corners;
    // Searching a block of cells on its own (plus the ring and the non-max
    // neighbours) gives exactly the corners of a whole-area pass inside the
    // block; a call costs about as much as a 20 x 30 px area, so blocks of
    // adjacent empty cells are searched together, and mostly empty levels
    // in one pass.
    std::vector<cv::KeyPoint> retry;
    if (4 * num_empty > 3 * ncols * nrows) {
      for (const cv::KeyPoint& kp :
           Fast(fast_roi_, o_.min_fast_threshold, area_)) {
        if (count[CellOf(kp, ncols, nrows)] == 0) retry.push_back(kp);
      }
    } else {
      constexpr int kMargin = kFastRing + 1;
      for (const cv::Rect& block : EmptyBlocks(count, ncols, nrows)) {
        const cv::Rect roi =
            cv::Rect(block.x - kMargin, block.y - kMargin,
                     block.width + 2 * kMargin, block.height + 2 * kMargin) &
            fast_roi_;
        const std::vector<cv::KeyPoint> found =
            Fast(roi, o_.min_fast_threshold, block);
        retry.insert(retry.end(), found.begin(), found.end());
      }
    }
    corners.insert(corners.end(), retry.begin(), retry.end());
    return corners;
  }

 private:
  // FAST with non-max suppression on `roi`, keeping corners inside `keep`.
  std::vector<cv::KeyPoint> Fast(const cv::Rect& roi, int threshold,
                                 const cv::Rect& keep) const {
    std::vector<cv::KeyPoint> found, kept;
    cv::FAST(image_(roi), found, threshold, true);
    kept.reserve(found.size());
    for (cv::KeyPoint kp : found) {
      kp.pt.x += roi.x;
      kp.pt.y += roi.y;
      if (keep.contains(cv::Point(cvRound(kp.pt.x), cvRound(kp.pt.y)))) {
        kept.push_back(kp);
      }
    }
    return kept;
  }

  int CellOf(const cv::KeyPoint& kp, int ncols, int nrows) const {
    // Inverse of the cell bounds in Detect(): x0(c) <= x < x0(c + 1).
    const int dx = cvRound(kp.pt.x) - area_.x, dy = cvRound(kp.pt.y) - area_.y;
    const int c = std::min(ncols - 1, ((dx + 1) * ncols - 1) / area_.width);
    const int r = std::min(nrows - 1, ((dy + 1) * nrows - 1) / area_.height);
    return r * ncols + c;
  }

  // Pixel bounds of cells [c0, c1) x [r0, r1); CellOf() inverts them.
  cv::Rect CellsRect(int c0, int c1, int r0, int r1, int ncols,
                     int nrows) const {
    const int x0 = area_.x + c0 * area_.width / ncols;
    const int x1 = area_.x + c1 * area_.width / ncols;
    const int y0 = area_.y + r0 * area_.height / nrows;
    const int y1 = area_.y + r1 * area_.height / nrows;
    return cv::Rect(x0, y0, x1 - x0, y1 - y0);
  }

  // Rectangles covering exactly the empty cells: runs of empty cells along
  // each row, stacked while the next row has the same run.
  std::vector<cv::Rect> EmptyBlocks(const std::vector<int>& count, int ncols,
                                    int nrows) const {
    struct Block {
      int c0, c1, r0, r1;
    };
    std::vector<Block> done, open, next;
    for (int r = 0; r <= nrows; ++r) {
      next.clear();
      for (int c = 0; r < nrows && c < ncols;) {
        if (count[r * ncols + c] > 0) {
          ++c;
          continue;
        }
        const int c0 = c;
        while (c < ncols && count[r * ncols + c] == 0) ++c;
        next.push_back({c0, c, r, r + 1});
      }
      for (const Block& b : open) {
        auto same = std::find_if(next.begin(), next.end(), [&](const Block& n) {
          return n.c0 == b.c0 && n.c1 == b.c1;
        });
        if (same != next.end()) {
          same->r0 = b.r0;
        } else {
          done.push_back(b);
        }
      }
      open.swap(next);
    }
    std::vector<cv::Rect> rects;
    for (const Block& b : done) {
      rects.push_back(CellsRect(b.c0, b.c1, b.r0, b.r1, ncols, nrows));
    }
    return rects;
  }

  const cv::Mat& image_;
  const OrbExtractorOptions& o_;
  cv::Rect area_, fast_roi_;
};

// The level's FAST corners spread by the quadtree, at most `budget`, in
// row-major order (level pixel indices).
std::vector<cv::KeyPoint> SelectCorners(const cv::Mat& image,
                                        const OrbExtractorOptions& options,
                                        int budget) {
  const LevelDetector detector(image, options);
  if (detector.empty() || budget <= 0) return {};
  const std::vector<cv::KeyPoint> corners = detector.Detect();
  std::vector<DistributionCandidate> candidates(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) {
    candidates[i].pt = Eigen::Vector2f(corners[i].pt.x, corners[i].pt.y);
    candidates[i].response = corners[i].response;
  }
  const cv::Rect& area = detector.area();
  std::vector<cv::KeyPoint> picked;
  for (const int i : DistributeQuadtree(
           candidates, Eigen::Vector2f(area.x, area.y),
           Eigen::Vector2f(area.x + area.width, area.y + area.height),
           budget)) {
    picked.push_back(corners[i]);
  }
  return picked;
}

}  // namespace

void OrbExtractorOptions::Check() const {
  DCSLAM_CHECK(max_num_features >= 1,
               "ORB: max_num_features must be >= 1, got " << max_num_features);
  DCSLAM_CHECK(scale_factor > 1.0 && scale_factor <= 4.0,
               "ORB: scale_factor must be in (1, 4], got " << scale_factor);
  DCSLAM_CHECK(num_levels >= 1 && num_levels <= 32,
               "ORB: num_levels must be in [1, 32], got " << num_levels);
  DCSLAM_CHECK(initial_fast_threshold >= 1 && initial_fast_threshold <= 254,
               "ORB: initial_fast_threshold must be in [1, 254], got "
                   << initial_fast_threshold);
  DCSLAM_CHECK(
      min_fast_threshold >= 1 && min_fast_threshold <= initial_fast_threshold,
      "ORB: min_fast_threshold must be in [1, initial_fast_threshold "
          << initial_fast_threshold << "], got " << min_fast_threshold);
  DCSLAM_CHECK(cell_size_px >= 8,
               "ORB: cell_size_px must be >= 8, got " << cell_size_px);
  DCSLAM_CHECK(edge_threshold_px >= kPatchRadius + 1,
               "ORB: edge_threshold_px must be >= "
                   << kPatchRadius + 1 << ", got " << edge_threshold_px);
}

ImagePyramid BuildImagePyramid(const cv::Mat& gray, double scale_factor,
                               int num_levels) {
  DCSLAM_CHECK(!gray.empty(), "ORB: empty image");
  DCSLAM_CHECK(gray.type() == CV_8UC1,
               "ORB: expected an 8-bit grey image (CV_8UC1), got type "
                   << gray.type() << " with " << gray.channels()
                   << " channels");
  DCSLAM_CHECK(scale_factor > 1.0, "ORB: scale_factor must be > 1");
  ImagePyramid pyramid;
  pyramid.levels.push_back(gray.clone());
  pyramid.scales.push_back(1.0);
  const double inv = 1.0 / scale_factor;
  for (int level = 1; level < num_levels; ++level) {
    const cv::Mat& prev = pyramid.levels.back();
    // cv::resize's own size rule for fx/fy, checked before calling it.
    if (cvRound(prev.cols * inv) < 1 || cvRound(prev.rows * inv) < 1) break;
    cv::Mat next;
    cv::resize(prev, next, cv::Size(), inv, inv, cv::INTER_LINEAR);
    pyramid.levels.push_back(next);
    pyramid.scales.push_back(pyramid.scales.back() * scale_factor);
  }
  return pyramid;
}

std::vector<int> FeaturesPerLevel(const OrbExtractorOptions& o) {
  const double ratio = 1.0 / o.scale_factor;
  double desired = o.max_num_features * (1.0 - ratio) /
                   (1.0 - std::pow(ratio, o.num_levels));
  std::vector<int> counts(o.num_levels, 0);
  int sum = 0;
  for (int level = 0; level + 1 < o.num_levels; ++level) {
    counts[level] = static_cast<int>(std::lround(desired));
    sum += counts[level];
    desired *= ratio;
  }
  counts.back() = std::max(o.max_num_features - sum, 0);
  return counts;
}

OrbExtractor::OrbExtractor(const OrbExtractorOptions& options)
    : options_(options) {
  options_.Check();
  features_per_level_ = FeaturesPerLevel(options_);
  double scale = 1.0;
  for (int level = 0; level < options_.num_levels; ++level) {
    scales_.push_back(scale);
    inv_sigma2_.push_back(1.0 / (scale * scale));
    scale *= options_.scale_factor;
  }
}

OrbFeatures OrbExtractor::Extract(const cv::Mat& gray) const {
  OrbFeatures out;
  out.pyramid =
      BuildImagePyramid(gray, options_.scale_factor, options_.num_levels);
  const BriefTable& brief = DefaultBriefTable();
  out.keypoints.reserve(options_.max_num_features);
  out.descriptors.reserve(options_.max_num_features);
  // One buffer for every level's blurred image (GaussianBlur keeps a
  // destination header of the right size): fewer fresh pages per call.
  const cv::Mat& level0 = out.pyramid.levels[0];
  cv::Mat blur_buffer(level0.rows, level0.cols, CV_8UC1);
  for (size_t level = 0; level < out.pyramid.levels.size(); ++level) {
    const cv::Mat& image = out.pyramid.levels[level];
    const std::vector<cv::KeyPoint> corners =
        SelectCorners(image, options_, features_per_level_[level]);
    if (corners.empty()) continue;
    // ORB-SLAM's descriptor smoothing; reflected borders never matter since
    // samples stay inside the image.
    cv::Mat blurred = blur_buffer(cv::Rect(0, 0, image.cols, image.rows));
    cv::GaussianBlur(image, blurred, cv::Size(7, 7), 2, 2,
                     cv::BORDER_REFLECT_101);
    const double scale = out.pyramid.scales[level];
    for (const cv::KeyPoint& corner : corners) {
      const int x = cvRound(corner.pt.x), y = cvRound(corner.pt.y);
      OrbKeypoint kp;
      kp.pt = LevelPixelToImage(x, y, scale);
      kp.angle_deg = IntensityCentroidAngleDeg(image, x, y);
      kp.response = corner.response;
      kp.octave = static_cast<int>(level);
      kp.size = static_cast<float>(2 * kPatchRadius + 1) * scale;
      out.keypoints.push_back(kp);
      out.descriptors.push_back(
          SteeredBrief(blurred, x, y, kp.angle_deg, brief));
    }
  }
  return out;
}

}  // namespace dcslam
