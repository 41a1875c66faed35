// A camera's intrinsics as COLMAP stores them (cameras.txt / cameras.bin /
// database "cameras" table): model id, image size and the model's parameter
// vector. Pixel coordinates use COLMAP's convention (see models.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "colmap_ext/sensor/models.h"
#include "colmap_ext/util/types.h"

namespace dcslam {

struct Camera {
  camera_t camera_id = kInvalidCameraId;
  CameraModelId model_id = CameraModelId::kInvalid;
  uint64_t width = 0;
  uint64_t height = 0;
  std::vector<double> params;
  // COLMAP's prior_focal_length flag: the focal length came from EXIF or the
  // user rather than the default 1.2 * max(width, height) guess.
  bool has_prior_focal_length = false;

  // COLMAP's defaults for the model (see CameraModelInitializeParams).
  // Throw dcslam::Error for an unknown model.
  static Camera CreateFromModelId(camera_t camera_id, CameraModelId model_id,
                                  double focal_length, size_t width,
                                  size_t height);
  static Camera CreateFromModelName(camera_t camera_id,
                                    const std::string& model_name,
                                    double focal_length, size_t width,
                                    size_t height);

  std::string ModelName() const;
  std::string ParamsInfo() const;
  // "p0, p1, ..." with shortest round-trip formatting (COLMAP prints six
  // significant digits; we keep full precision).
  std::string ParamsToString() const;
  // Parses the ParamsToString format; returns false (params unchanged) if
  // the text is not a valid parameter list for model_id.
  bool SetParamsFromString(const std::string& text);
  // Known model and params.size() matches it.
  bool VerifyParams() const;
  bool HasBogusParams(double min_focal_length_ratio,
                      double max_focal_length_ratio,
                      double max_extra_param) const;
  // All extra (distortion) parameters are within 1e-8 of zero (COLMAP).
  bool IsUndistorted() const;
  bool IsFisheye() const;

  std::vector<size_t> FocalLengthIdxs() const;
  std::vector<size_t> PrincipalPointIdxs() const;
  std::vector<size_t> ExtraParamsIdxs() const;

  double MeanFocalLength() const;
  // Throws unless the model has a single focal length.
  double FocalLength() const;
  // For single-focal models both return f (as COLMAP 4.x).
  double FocalLengthX() const;
  double FocalLengthY() const;
  void SetFocalLength(double focal_length);  // Sets every focal parameter.
  // Throw unless the model has separate fx, fy.
  void SetFocalLengthX(double focal_length_x);
  void SetFocalLengthY(double focal_length_y);
  double PrincipalPointX() const;
  double PrincipalPointY() const;
  void SetPrincipalPointX(double cx);
  void SetPrincipalPointY(double cy);
  Eigen::Matrix3d CalibrationMatrix() const;

  // Camera-frame point -> pixel; the caller ensures z > 0.
  Eigen::Vector2d ImgFromCam(const Eigen::Vector3d& cam_point) const;
  // Pixel -> point (u, v) on the normalized image plane z = 1.
  Eigen::Vector2d CamFromImg(const Eigen::Vector2d& image_point) const;
  double CamFromImgThreshold(double pixel_threshold) const;

  // COLMAP's Rescale: new size round(scale * size); focal lengths and
  // principal point follow the actual per-axis size ratio.
  void Rescale(double scale);
  void Rescale(size_t new_width, size_t new_height);

  bool operator==(const Camera& other) const;
  bool operator!=(const Camera& other) const { return !(*this == other); }
};

std::ostream& operator<<(std::ostream& stream, const Camera& camera);

}  // namespace dcslam
