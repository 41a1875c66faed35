// The localization camera as the SLAM sees it: a rectified pinhole model
// (undistorted keypoints), the stereo baseline, the ORB pyramid's scale
// ladder, and the close/far depth split. Shared, immutable, by every frame.
#pragma once

#include <cmath>
#include <vector>

#include "colmap_ext/sensor/camera.h"
#include "slam_frontend/optimization/stereo_camera.h"

namespace dcslam {

struct SlamCamera {
  Camera camera;         // The raw COLMAP camera the keypoints came from.
  StereoCamera pinhole;  // Undistorted model used by every geometric step.
  int width = 0;
  int height = 0;
  // Bounds of the undistorted image (COLMAP px); equal to the image for a
  // camera without distortion.
  float min_x = 0.f, max_x = 0.f, min_y = 0.f, max_y = 0.f;

  double scale_factor = 1.2;
  std::vector<double> scales;      // scale_factor^level.
  std::vector<double> inv_sigma2;  // 1 / scales^2.
  // Stereo points closer than this are "close": their depth is trusted
  // enough to create landmarks from one frame (ORB-SLAM2's ThDepth).
  double close_depth_m = 0.0;

  int num_levels() const { return static_cast<int>(scales.size()); }
  bool IsStereo() const { return pinhole.baseline_m > 0.0; }
  double fx_baseline() const { return pinhole.fx * pinhole.baseline_m; }
  bool IsInImage(double x, double y) const {
    return x >= min_x && x < max_x && y >= min_y && y < max_y;
  }
  Eigen::Vector2d Project(const Eigen::Vector3d& point_cam) const {
    const double inv_z = 1.0 / point_cam.z();
    return {pinhole.fx * point_cam.x() * inv_z + pinhole.cx,
            pinhole.fy * point_cam.y() * inv_z + pinhole.cy};
  }
  // Camera-frame point from an undistorted pixel and a depth.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& uv, double depth) const {
    return {(uv.x() - pinhole.cx) * depth / pinhole.fx,
            (uv.y() - pinhole.cy) * depth / pinhole.fy, depth};
  }
  // Pyramid level at which a landmark at `distance` is expected, given the
  // distance range over which it was seen (ORB-SLAM2's PredictScale).
  int PredictLevel(double distance, double max_distance) const {
    const double ratio = max_distance / distance;
    int level =
        static_cast<int>(std::ceil(std::log(ratio) / std::log(scale_factor)));
    if (level < 0) level = 0;
    if (level >= num_levels()) level = num_levels() - 1;
    return level;
  }
};

}  // namespace dcslam
