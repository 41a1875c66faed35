// A uniform voxel hash grid over 3D points, so the linker finds the
// landmarks a camera may see by querying the box around its view frustum
// instead of testing every landmark against every image.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace dcslam {

class PointGrid {
 public:
  // Throws dcslam::Error unless cell_size_m is finite and > 0.
  explicit PointGrid(double cell_size_m);

  // Cells are counted from `origin` (default: the first point inserted),
  // so large (e.g. UTM) coordinates are fine.
  PointGrid(double cell_size_m, const Eigen::Vector3d& origin);

  // Whether xyz is finite and within ~2^20 cells of the origin (always
  // true before the first insert without an origin).
  bool InRange(const Eigen::Vector3d& xyz) const;

  // Ids need not be unique or ordered. Throws dcslam::Error for a point
  // that is not InRange.
  void Insert(uint64_t id, const Eigen::Vector3d& xyz);

  // Ids of the points inside the closed box [min_corner, max_corner],
  // ascending (duplicates kept). An empty or non-finite box finds nothing.
  // Visits only occupied cells, so a huge box costs no more than a scan.
  std::vector<uint64_t> QueryBox(const Eigen::Vector3d& min_corner,
                                 const Eigen::Vector3d& max_corner) const;

  size_t size() const { return points_.size(); }
  size_t NumCells() const { return cells_.size(); }
  double cell_size() const { return cell_size_; }

 private:
  struct Entry {
    uint64_t id;
    Eigen::Vector3d xyz;
  };
  Eigen::Vector3i CellOf(const Eigen::Vector3d& xyz) const;
  static uint64_t Key(const Eigen::Vector3i& cell);
  static Eigen::Vector3i CellOfKey(uint64_t key);

  double cell_size_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  bool has_origin_ = false;
  std::vector<Entry> points_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

}  // namespace dcslam
