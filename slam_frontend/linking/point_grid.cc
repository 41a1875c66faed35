#include "slam_frontend/linking/point_grid.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

// 21 bits per axis: cells -2^20 .. 2^20 - 1 (262 km at 0.25 m cells).
constexpr int kBits = 21;
constexpr int64_t kOffset = int64_t{1} << (kBits - 1);
constexpr int64_t kMask = (int64_t{1} << kBits) - 1;

bool InBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
           const Eigen::Vector3d& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

}  // namespace

PointGrid::PointGrid(double cell_size_m) : cell_size_(cell_size_m) {
  DCSLAM_CHECK(std::isfinite(cell_size_m) && cell_size_m > 0,
               "PointGrid: cell size must be > 0, got " << cell_size_m);
}

PointGrid::PointGrid(double cell_size_m, const Eigen::Vector3d& origin)
    : PointGrid(cell_size_m) {
  DCSLAM_CHECK(origin.allFinite(), "PointGrid: the origin is not finite");
  origin_ = origin;
  has_origin_ = true;
}

bool PointGrid::InRange(const Eigen::Vector3d& xyz) const {
  if (!xyz.allFinite()) return false;
  if (!has_origin_) return true;
  return ((xyz - origin_).array().abs() < (kOffset - 1) * cell_size_).all();
}

Eigen::Vector3i PointGrid::CellOf(const Eigen::Vector3d& xyz) const {
  Eigen::Vector3i cell;
  for (int k = 0; k < 3; ++k) {
    const double c = std::floor((xyz[k] - origin_[k]) / cell_size_);
    cell[k] = static_cast<int>(std::clamp(c, static_cast<double>(-kOffset),
                                          static_cast<double>(kOffset - 1)));
  }
  return cell;
}

uint64_t PointGrid::Key(const Eigen::Vector3i& cell) {
  uint64_t key = 0;
  for (int k = 0; k < 3; ++k) {
    key = (key << kBits) | static_cast<uint64_t>((cell[k] + kOffset) & kMask);
  }
  return key;
}

Eigen::Vector3i PointGrid::CellOfKey(uint64_t key) {
  Eigen::Vector3i cell;
  for (int k = 2; k >= 0; --k) {
    cell[k] = static_cast<int>(static_cast<int64_t>(key & kMask) - kOffset);
    key >>= kBits;
  }
  return cell;
}

void PointGrid::Insert(uint64_t id, const Eigen::Vector3d& xyz) {
  DCSLAM_CHECK(xyz.allFinite(), "PointGrid: point " << id << " is not finite");
  if (!has_origin_) {
    origin_ = xyz;
    has_origin_ = true;
  }
  DCSLAM_CHECK(InRange(xyz), "PointGrid: point "
                                 << id << " (" << xyz.transpose()
                                 << ") is too far from the origin ("
                                 << origin_.transpose() << ") for the grid");
  DCSLAM_CHECK(points_.size() < UINT32_MAX, "PointGrid: too many points");
  cells_[Key(CellOf(xyz))].push_back(static_cast<uint32_t>(points_.size()));
  points_.push_back({id, xyz});
}

std::vector<uint64_t> PointGrid::QueryBox(
    const Eigen::Vector3d& min_corner,
    const Eigen::Vector3d& max_corner) const {
  std::vector<uint64_t> found;
  if (!min_corner.allFinite() || !max_corner.allFinite() ||
      !(min_corner.array() <= max_corner.array()).all()) {
    return found;
  }
  const Eigen::Vector3i lo = CellOf(min_corner), hi = CellOf(max_corner);
  const auto collect = [&](const std::vector<uint32_t>& items) {
    for (uint32_t i : items) {
      if (InBox(points_[i].xyz, min_corner, max_corner)) {
        found.push_back(points_[i].id);
      }
    }
  };
  const Eigen::Vector3d span = (hi - lo).cast<double>().array() + 1.0;
  if (span.prod() > static_cast<double>(cells_.size())) {
    for (const auto& [key, items] : cells_) {
      const Eigen::Vector3i c = CellOfKey(key);
      if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all()) {
        collect(items);
      }
    }
  } else {
    for (int x = lo.x(); x <= hi.x(); ++x) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const auto it = cells_.find(Key(Eigen::Vector3i(x, y, z)));
          if (it != cells_.end()) collect(it->second);
        }
      }
    }
  }
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace dcslam
