// COLMAP's image undistortion (colmap image_undistorter): the undistorted
// PINHOLE camera for a distorted one, and the image warp between the two.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "colmap_ext/sensor/camera.h"

namespace dcslam {

// Same fields, defaults and meaning as COLMAP 3.8's UndistortCameraOptions
// (and the image_undistorter flags of the same names).
struct UndistortCameraOptions {
  // Fraction in [0, 1] of blank pixels allowed in the undistorted image:
  // 0 crops to valid pixels only, 1 keeps every distorted pixel.
  double blank_pixels = 0.0;
  // Clamp of the scale change used to satisfy blank_pixels.
  double min_scale = 0.2;
  double max_scale = 2.0;
  // Upper bound of the undistorted width and height, -1 for none.
  int max_image_size = -1;
  // Region of interest in the distorted image, as fractions of its size.
  double roi_min_x = 0.0;
  double roi_min_y = 0.0;
  double roi_max_x = 1.0;
  double roi_max_y = 1.0;

  // Throws dcslam::Error naming the offending option.
  void Check() const;
};

// COLMAP's UndistortCamera: the PINHOLE camera image_undistorter writes for
// `camera` (bit-identical width, height, fx, fy, cx, cy to COLMAP 3.8). The
// camera id is kept. Note image_undistorter itself leaves cameras with
// IsUndistorted() unchanged (any model, ROI and max_image_size ignored).
Camera UndistortCamera(const UndistortCameraOptions& options,
                       const Camera& camera);

// Maps a pixel of `distorted_camera` to the pixel seeing the same ray in
// `undistorted_camera`, and back. Both in COLMAP pixel coordinates.
Eigen::Vector2d UndistortPoint(const Eigen::Vector2d& distorted_point,
                               const Camera& distorted_camera,
                               const Camera& undistorted_camera);
Eigen::Vector2d DistortPoint(const Eigen::Vector2d& undistorted_point,
                             const Camera& undistorted_camera,
                             const Camera& distorted_camera);

// Resamples `source_image` (taken by source_camera) into target_camera by
// inverse mapping with bilinear interpolation (cv::remap). Like COLMAP,
// target pixels whose source point lacks all four neighbours are 0, and a
// target smaller than half the source in either dimension is rendered at
// source resolution and then downsized (INTER_AREA) to avoid aliasing.
// Any depth / channel count cv::remap supports.
void WarpImageBetweenCameras(const Camera& source_camera,
                             const Camera& target_camera,
                             const cv::Mat& source_image,
                             cv::Mat* target_image);

// UndistortCamera + WarpImageBetweenCameras. Throws if the image size does
// not match distorted_camera.
void UndistortImage(const UndistortCameraOptions& options,
                    const cv::Mat& distorted_image,
                    const Camera& distorted_camera, cv::Mat* undistorted_image,
                    Camera* undistorted_camera);

}  // namespace dcslam
