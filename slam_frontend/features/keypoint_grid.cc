#include "slam_frontend/features/keypoint_grid.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

// ORB-SLAM uses 64 x 48 cells (10 px at 640 x 480); keep ~10 px square
// cells at that resolution and ~64 columns at any other.
constexpr int kTargetColumns = 64;

}  // namespace

KeypointGrid::KeypointGrid(const std::vector<Eigen::Vector2f>& points,
                           const std::vector<int>& octaves, int width,
                           int height)
    : points_(points), octaves_(octaves) {
  DCSLAM_CHECK(points.size() == octaves.size(),
               "KeypointGrid: " << points.size() << " points but "
                                << octaves.size() << " octaves");
  DCSLAM_CHECK(width > 0 && height > 0,
               "KeypointGrid: bad image size " << width << " x " << height);
  DCSLAM_CHECK(points.size() < UINT32_MAX, "KeypointGrid: too many points");
  cell_size_ = std::max(1.f, static_cast<float>(width) / kTargetColumns);
  cols_ = std::max(1, static_cast<int>(std::ceil(width / cell_size_)));
  rows_ = std::max(1, static_cast<int>(std::ceil(height / cell_size_)));
  std::vector<uint32_t> cell_of(points.size());
  cell_start_.assign(static_cast<size_t>(cols_) * rows_ + 1, 0);
  for (size_t i = 0; i < points.size(); ++i) {
    DCSLAM_CHECK(points[i].allFinite(),
                 "KeypointGrid: point " << i << " is not finite");
    cell_of[i] = CellY(points[i].y()) * cols_ + CellX(points[i].x());
    ++cell_start_[cell_of[i] + 1];
  }
  for (size_t c = 1; c < cell_start_.size(); ++c) {
    cell_start_[c] += cell_start_[c - 1];
  }
  cell_items_.resize(points.size());
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < points.size(); ++i) {
    cell_items_[fill[cell_of[i]]++] = static_cast<uint32_t>(i);
  }
}

int KeypointGrid::CellX(float x) const {
  const float c = std::floor(x / cell_size_);
  return static_cast<int>(std::clamp(c, 0.f, static_cast<float>(cols_ - 1)));
}

int KeypointGrid::CellY(float y) const {
  const float r = std::floor(y / cell_size_);
  return static_cast<int>(std::clamp(r, 0.f, static_cast<float>(rows_ - 1)));
}

std::vector<uint32_t> KeypointGrid::FeaturesInArea(float x, float y,
                                                   float radius, int min_octave,
                                                   int max_octave) const {
  std::vector<uint32_t> found;
  if (!(radius >= 0.f) || !std::isfinite(x) || !std::isfinite(y)) {
    return found;
  }
  // Clamped cells hold the points beyond the border, so clamping the query
  // window the same way cannot miss any.
  const int c0 = CellX(x - radius), c1 = CellX(x + radius);
  const int r0 = CellY(y - radius), r1 = CellY(y + radius);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const size_t cell = static_cast<size_t>(r) * cols_ + c;
      for (uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const uint32_t i = cell_items_[k];
        if (min_octave >= 0 && octaves_[i] < min_octave) continue;
        if (max_octave >= 0 && octaves_[i] > max_octave) continue;
        const Eigen::Vector2f& p = points_[i];
        if (std::abs(p.x() - x) <= radius && std::abs(p.y() - y) <= radius) {
          found.push_back(i);
        }
      }
    }
  }
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace dcslam
