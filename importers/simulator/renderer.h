// Renders sensor images of a Scene through any COLMAP camera model:
// per-pixel rays (distortion included), per-tile object culling, optional
// supersampling and motion blur, then exposure, vignetting, optical blur,
// shot/read noise and sRGB quantization.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/sensor/camera.h"
#include "importers/simulator/scene.h"

namespace dcslam {

struct RenderOptions {
  bool grayscale = false;
  int supersampling = 1;  // n x n rays per pixel.
  // Relative to auto-exposure (1: the ground's mean maps to mid-grey).
  double exposure = 1.0;
  double vignetting = 0.15;      // Relative fall-off at the image corner.
  double optical_blur_px = 0.5;  // Gaussian sigma of the lens PSF.
  double full_well_e = 8000.0;   // Shot noise: electrons at full scale.
  double read_noise_e = 6.0;
  int motion_blur_samples = 1;  // Poses averaged over the exposure.
  double exposure_time_s = 0.004;
  bool write_depth = false;

  void Check() const;
};

// Unit ray directions (camera frame) and angular pixel sizes, computed once
// per camera because undistortion is iterative.
class CameraRays {
 public:
  explicit CameraRays(const Camera& camera);
  int width() const { return width_; }
  int height() const { return height_; }
  // Direction through COLMAP image point (x, y), interpolated.
  Eigen::Vector3d Ray(double x, double y) const;
  Eigen::Vector3d PixelRay(int col, int row) const {
    const float* d = &dirs_[3 * (static_cast<size_t>(row) * width_ + col)];
    return Eigen::Vector3d(d[0], d[1], d[2]);
  }
  double PixelAngle(int col, int row) const {
    return angles_[static_cast<size_t>(row) * width_ + col];
  }

 private:
  int width_ = 0, height_ = 0;
  std::vector<float> dirs_;    // 3 per pixel centre.
  std::vector<float> angles_;  // Radians per pixel.
};

struct RenderedImage {
  cv::Mat image;  // CV_8UC1 or CV_8UC3 (BGR, for cv::imwrite).
  cv::Mat depth;  // CV_32FC1 camera-frame z (metres), 0 for sky; optional.
};

// `cam_from_world` holds one pose per motion-blur sample (>= 1); depth is
// taken from the middle one. `gain` scales exposure (auto-exposure drift,
// dark frames); `noise_seed` makes the sensor noise reproducible.
// Linear signal = radiance * options.exposure * gain * scene.auto_exposure().
RenderedImage RenderImage(const Scene& scene, const CameraRays& rays,
                          const std::vector<Rigid3d>& cam_from_world,
                          const RenderOptions& options, double gain,
                          uint64_t noise_seed);

}  // namespace dcslam
