// Fast area queries over keypoints (ORB-SLAM's frame grid): a uniform grid
// of cells over the image, each listing its keypoints in index order.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dcslam {

class KeypointGrid {
 public:
  // `points` in COLMAP pixels; those outside [0, width) x [0, height) (e.g.
  // undistorted keypoints) go to the border cells, so queries still find
  // them. Throws dcslam::Error on a size mismatch or an empty image.
  KeypointGrid(const std::vector<Eigen::Vector2f>& points,
               const std::vector<int>& octaves, int width, int height);

  // Indices with |p - (x, y)|_inf <= radius (square window like ORB-SLAM),
  // octave filter min_octave..max_octave (-1 = no bound). Sorted ascending.
  std::vector<uint32_t> FeaturesInArea(float x, float y, float radius,
                                       int min_octave = -1,
                                       int max_octave = -1) const;

  size_t size() const { return points_.size(); }

 private:
  int CellX(float x) const;
  int CellY(float y) const;

  std::vector<Eigen::Vector2f> points_;
  std::vector<int> octaves_;
  float cell_size_ = 1.f;
  int cols_ = 1, rows_ = 1;
  std::vector<uint32_t> cell_start_;  // CSR: cols_ * rows_ + 1 offsets.
  std::vector<uint32_t> cell_items_;
};

}  // namespace dcslam
