#include "colmap_ext/sensor/undistortion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

// Extremes of the undistorted projections of the distorted image border.
struct BorderExtent {
  double left_min_x = std::numeric_limits<double>::max();
  double left_max_x = std::numeric_limits<double>::lowest();
  double right_min_x = std::numeric_limits<double>::max();
  double right_max_x = std::numeric_limits<double>::lowest();
  double top_min_y = std::numeric_limits<double>::max();
  double top_max_y = std::numeric_limits<double>::lowest();
  double bottom_min_y = std::numeric_limits<double>::max();
  double bottom_max_y = std::numeric_limits<double>::lowest();
};

void Extend(double value, double* min_value, double* max_value) {
  *min_value = std::min(*min_value, value);
  *max_value = std::max(*max_value, value);
}

// Like COLMAP, the rows / columns walked are limited to the ROI but the
// left / right (top / bottom) border stays the full image's.
BorderExtent ComputeBorderExtent(const Camera& camera,
                                 const Camera& undistorted, size_t roi_min_x,
                                 size_t roi_min_y, size_t roi_max_x,
                                 size_t roi_max_y) {
  const auto undistort = [&](double x, double y) {
    return UndistortPoint(Eigen::Vector2d(x, y), camera, undistorted);
  };
  BorderExtent e;
  for (size_t y = roi_min_y; y < roi_max_y; ++y) {
    Extend(undistort(0.5, y + 0.5).x(), &e.left_min_x, &e.left_max_x);
    Extend(undistort(camera.width - 0.5, y + 0.5).x(), &e.right_min_x,
           &e.right_max_x);
  }
  for (size_t x = roi_min_x; x < roi_max_x; ++x) {
    Extend(undistort(x + 0.5, 0.5).y(), &e.top_min_y, &e.top_max_y);
    Extend(undistort(x + 0.5, camera.height - 0.5).y(), &e.bottom_min_y,
           &e.bottom_max_y);
  }
  return e;
}

// Scales the undistorted image about the origin so that its border lands
// between the "keep all pixels" and "no blank pixels" extremes.
void FitToBorder(const UndistortCameraOptions& options, const BorderExtent& e,
                 Camera* undistorted) {
  const double cx = undistorted->PrincipalPointX();
  const double cy = undistorted->PrincipalPointY();
  const double w = static_cast<double>(undistorted->width);
  const double h = static_cast<double>(undistorted->height);

  const double min_scale_x =
      std::min(cx / (cx - e.left_min_x), (w - 0.5 - cx) / (e.right_max_x - cx));
  const double min_scale_y =
      std::min(cy / (cy - e.top_min_y), (h - 0.5 - cy) / (e.bottom_max_y - cy));
  const double max_scale_x =
      std::max(cx / (cx - e.left_max_x), (w - 0.5 - cx) / (e.right_min_x - cx));
  const double max_scale_y =
      std::max(cy / (cy - e.top_max_y), (h - 0.5 - cy) / (e.bottom_min_y - cy));

  const double blank = options.blank_pixels;
  const double scale_x =
      std::clamp(1.0 / (min_scale_x * blank + max_scale_x * (1.0 - blank)),
                 options.min_scale, options.max_scale);
  const double scale_y =
      std::clamp(1.0 / (min_scale_y * blank + max_scale_y * (1.0 - blank)),
                 options.min_scale, options.max_scale);

  const uint64_t old_width = undistorted->width;
  const uint64_t old_height = undistorted->height;
  undistorted->width = static_cast<uint64_t>(std::max(1.0, scale_x * w));
  undistorted->height = static_cast<uint64_t>(std::max(1.0, scale_y * h));
  undistorted->SetPrincipalPointX(cx * static_cast<double>(undistorted->width) /
                                  old_width);
  undistorted->SetPrincipalPointY(
      cy * static_cast<double>(undistorted->height) / old_height);
}

// Remap tables from target pixels to source pixels, both in OpenCV's
// integer-centre convention (COLMAP's minus 0.5). Points without four valid
// neighbours are sent far outside so that BORDER_CONSTANT yields 0 exactly.
void BuildRemapTable(const Camera& source_camera, const Camera& target_camera,
                     cv::Mat* map_x, cv::Mat* map_y) {
  const int rows = static_cast<int>(target_camera.height);
  const int cols = static_cast<int>(target_camera.width);
  const double max_x = static_cast<double>(source_camera.width) - 1.0;
  const double max_y = static_cast<double>(source_camera.height) - 1.0;
  constexpr float kOutside = -4.0f;
  map_x->create(rows, cols, CV_32FC1);
  map_y->create(rows, cols, CV_32FC1);
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      float* row_x = map_x->ptr<float>(r);
      float* row_y = map_y->ptr<float>(r);
      for (int c = 0; c < cols; ++c) {
        const Eigen::Vector2d source =
            DistortPoint(Eigen::Vector2d(c + 0.5, r + 0.5), target_camera,
                         source_camera) -
            Eigen::Vector2d(0.5, 0.5);
        // COLMAP's validity rule: floor(x) >= 0 and floor(x) + 1 < width.
        const bool valid = source.x() >= 0.0 && source.x() < max_x &&
                           source.y() >= 0.0 && source.y() < max_y;
        row_x[c] = valid ? static_cast<float>(source.x()) : kOutside;
        row_y[c] = valid ? static_cast<float>(source.y()) : kOutside;
      }
    }
  });
}

}  // namespace

void UndistortCameraOptions::Check() const {
  DCSLAM_CHECK(blank_pixels >= 0 && blank_pixels <= 1,
               "blank_pixels must be in [0, 1], got " << blank_pixels);
  DCSLAM_CHECK(min_scale > 0, "min_scale must be > 0, got " << min_scale);
  DCSLAM_CHECK(min_scale <= max_scale, "min_scale (" << min_scale
                                                     << ") > max_scale ("
                                                     << max_scale << ")");
  DCSLAM_CHECK(max_image_size != 0,
               "max_image_size must be > 0 or -1 (no limit), got 0");
  DCSLAM_CHECK(roi_min_x >= 0 && roi_min_y >= 0,
               "roi_min_x / roi_min_y must be >= 0, got " << roi_min_x << " / "
                                                          << roi_min_y);
  DCSLAM_CHECK(roi_max_x <= 1 && roi_max_y <= 1,
               "roi_max_x / roi_max_y must be <= 1, got " << roi_max_x << " / "
                                                          << roi_max_y);
  DCSLAM_CHECK(roi_min_x < roi_max_x && roi_min_y < roi_max_y,
               "ROI is empty: x [" << roi_min_x << ", " << roi_max_x << "), y ["
                                   << roi_min_y << ", " << roi_max_y << ")");
}

Camera UndistortCamera(const UndistortCameraOptions& options,
                       const Camera& camera) {
  options.Check();
  DCSLAM_CHECK(camera.VerifyParams(),
               "UndistortCamera: invalid camera " << camera);
  DCSLAM_CHECK(camera.width > 0 && camera.height > 0,
               "UndistortCamera: camera has no image size: " << camera);

  Camera undistorted;
  undistorted.camera_id = camera.camera_id;
  undistorted.model_id = CameraModelId::kPinhole;
  undistorted.width = camera.width;
  undistorted.height = camera.height;
  undistorted.params = {camera.FocalLengthX(), camera.FocalLengthY(),
                        camera.PrincipalPointX(), camera.PrincipalPointY()};

  size_t roi_min_x = 0;
  size_t roi_min_y = 0;
  size_t roi_max_x = camera.width;
  size_t roi_max_y = camera.height;
  const bool roi_enabled = options.roi_min_x > 0.0 || options.roi_min_y > 0.0 ||
                           options.roi_max_x < 1.0 || options.roi_max_y < 1.0;
  if (roi_enabled) {
    const auto to_pixels = [](double fraction, uint64_t size) {
      return static_cast<size_t>(std::round(fraction * size));
    };
    roi_min_x = std::min<size_t>(to_pixels(options.roi_min_x, camera.width),
                                 camera.width - 1);
    roi_min_y = std::min<size_t>(to_pixels(options.roi_min_y, camera.height),
                                 camera.height - 1);
    roi_max_x =
        std::max(to_pixels(options.roi_max_x, camera.width), roi_min_x + 1);
    roi_max_y =
        std::max(to_pixels(options.roi_max_y, camera.height), roi_min_y + 1);
    undistorted.width = roi_max_x - roi_min_x;
    undistorted.height = roi_max_y - roi_min_y;
    undistorted.SetPrincipalPointX(camera.PrincipalPointX() -
                                   static_cast<double>(roi_min_x));
    undistorted.SetPrincipalPointY(camera.PrincipalPointY() -
                                   static_cast<double>(roi_min_y));
  }

  const bool is_pinhole = camera.model_id == CameraModelId::kSimplePinhole ||
                          camera.model_id == CameraModelId::kPinhole;
  if (roi_enabled || !is_pinhole) {
    const BorderExtent extent = ComputeBorderExtent(
        camera, undistorted, roi_min_x, roi_min_y, roi_max_x, roi_max_y);
    FitToBorder(options, extent, &undistorted);
  }

  if (options.max_image_size > 0) {
    const double max_image_scale = std::min(
        options.max_image_size / static_cast<double>(undistorted.width),
        options.max_image_size / static_cast<double>(undistorted.height));
    if (max_image_scale < 1.0) undistorted.Rescale(max_image_scale);
  }
  return undistorted;
}

Eigen::Vector2d UndistortPoint(const Eigen::Vector2d& distorted_point,
                               const Camera& distorted_camera,
                               const Camera& undistorted_camera) {
  return undistorted_camera.ImgFromCam(
      distorted_camera.CamFromImg(distorted_point).homogeneous());
}

Eigen::Vector2d DistortPoint(const Eigen::Vector2d& undistorted_point,
                             const Camera& undistorted_camera,
                             const Camera& distorted_camera) {
  return distorted_camera.ImgFromCam(
      undistorted_camera.CamFromImg(undistorted_point).homogeneous());
}

void WarpImageBetweenCameras(const Camera& source_camera,
                             const Camera& target_camera,
                             const cv::Mat& source_image,
                             cv::Mat* target_image) {
  DCSLAM_CHECK(target_image != nullptr, "WarpImageBetweenCameras: no output");
  DCSLAM_CHECK(
      !source_image.empty() &&
          static_cast<uint64_t>(source_image.cols) == source_camera.width &&
          static_cast<uint64_t>(source_image.rows) == source_camera.height,
      "WarpImageBetweenCameras: image is "
          << source_image.cols << "x" << source_image.rows << " but camera is "
          << source_camera.width << "x" << source_camera.height);
  DCSLAM_CHECK(target_camera.width > 0 && target_camera.height > 0,
               "WarpImageBetweenCameras: target camera has no image size");

  // COLMAP >= 3.9 warps directly unless the target is under half the source
  // size; 3.8 always warped at source size and then resized.
  const double min_ratio = std::min(
      static_cast<double>(target_camera.width) / source_camera.width,
      static_cast<double>(target_camera.height) / source_camera.height);
  Camera warp_camera = target_camera;
  if (min_ratio < 0.5) {
    warp_camera.Rescale(source_camera.width, source_camera.height);
  }

  cv::Mat map_x, map_y;
  BuildRemapTable(source_camera, warp_camera, &map_x, &map_y);
  cv::Mat warped;
  cv::remap(source_image, warped, map_x, map_y, cv::INTER_LINEAR,
            cv::BORDER_CONSTANT, cv::Scalar::all(0));
  if (min_ratio < 0.5) {
    cv::resize(warped, *target_image,
               cv::Size(static_cast<int>(target_camera.width),
                        static_cast<int>(target_camera.height)),
               0, 0, cv::INTER_AREA);
  } else {
    *target_image = warped;
  }
}

void UndistortImage(const UndistortCameraOptions& options,
                    const cv::Mat& distorted_image,
                    const Camera& distorted_camera, cv::Mat* undistorted_image,
                    Camera* undistorted_camera) {
  DCSLAM_CHECK(undistorted_image != nullptr && undistorted_camera != nullptr,
               "UndistortImage: null output");
  DCSLAM_CHECK(
      static_cast<uint64_t>(distorted_image.cols) == distorted_camera.width &&
          static_cast<uint64_t>(distorted_image.rows) ==
              distorted_camera.height,
      "UndistortImage: image is " << distorted_image.cols << "x"
                                  << distorted_image.rows << " but camera is "
                                  << distorted_camera.width << "x"
                                  << distorted_camera.height);
  *undistorted_camera = UndistortCamera(options, distorted_camera);
  WarpImageBetweenCameras(distorted_camera, *undistorted_camera,
                          distorted_image, undistorted_image);
}

}  // namespace dcslam
