#include "colmap_ext/sensor/camera.h"

#include <charconv>
#include <cmath>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/string.h"

namespace dcslam {
namespace {

// Index of the i-th focal / principal point parameter, without allocating.
size_t FocalIdx(CameraModelId model_id, size_t i) {
  return VisitCameraModel(model_id, [i](auto model) {
    const auto& idxs = decltype(model)::focal_length_idxs;
    return idxs[std::min(i, idxs.size() - 1)];
  });
}

size_t NumFocal(CameraModelId model_id) {
  return VisitCameraModel(model_id, [](auto model) {
    return decltype(model)::focal_length_idxs.size();
  });
}

size_t PrincipalIdx(CameraModelId model_id, size_t i) {
  return VisitCameraModel(model_id, [i](auto model) {
    return decltype(model)::principal_point_idxs[i];
  });
}

}  // namespace

Camera Camera::CreateFromModelId(camera_t camera_id, CameraModelId model_id,
                                 double focal_length, size_t width,
                                 size_t height) {
  DCSLAM_CHECK(ExistsCameraModelWithId(model_id),
               "Unknown camera model id " << static_cast<int>(model_id));
  Camera camera;
  camera.camera_id = camera_id;
  camera.model_id = model_id;
  camera.width = width;
  camera.height = height;
  camera.params =
      CameraModelInitializeParams(model_id, focal_length, width, height);
  return camera;
}

Camera Camera::CreateFromModelName(camera_t camera_id,
                                   const std::string& model_name,
                                   double focal_length, size_t width,
                                   size_t height) {
  const CameraModelId model_id = CameraModelNameToId(model_name);
  DCSLAM_CHECK(model_id != CameraModelId::kInvalid,
               "Unknown camera model name '" << model_name << "'");
  return CreateFromModelId(camera_id, model_id, focal_length, width, height);
}

std::string Camera::ModelName() const { return CameraModelIdToName(model_id); }

std::string Camera::ParamsInfo() const {
  return CameraModelParamsInfo(model_id);
}

std::string Camera::ParamsToString() const {
  std::string text;
  char buffer[32];
  for (size_t i = 0; i < params.size(); ++i) {
    const auto result =
        std::to_chars(buffer, buffer + sizeof(buffer), params[i]);
    if (i > 0) text += ", ";
    text.append(buffer, result.ptr);
  }
  return text;
}

bool Camera::SetParamsFromString(const std::string& text) {
  std::vector<double> new_params;
  if (!Trim(text).empty()) {
    for (const std::string& item : Split(text, ',')) {
      double value = 0;
      if (!ParseDouble(item, &value)) return false;
      new_params.push_back(value);
    }
  }
  if (!CameraModelVerifyParams(model_id, new_params)) return false;
  params = std::move(new_params);
  return true;
}

bool Camera::VerifyParams() const {
  return CameraModelVerifyParams(model_id, params);
}

bool Camera::HasBogusParams(double min_focal_length_ratio,
                            double max_focal_length_ratio,
                            double max_extra_param) const {
  return CameraModelHasBogusParams(model_id, params, width, height,
                                   min_focal_length_ratio,
                                   max_focal_length_ratio, max_extra_param);
}

bool Camera::IsUndistorted() const {
  for (const size_t idx : ExtraParamsIdxs()) {
    if (std::abs(params.at(idx)) > 1e-8) return false;
  }
  return true;
}

bool Camera::IsFisheye() const { return CameraModelIsFisheye(model_id); }

std::vector<size_t> Camera::FocalLengthIdxs() const {
  return CameraModelFocalLengthIdxs(model_id);
}

std::vector<size_t> Camera::PrincipalPointIdxs() const {
  return CameraModelPrincipalPointIdxs(model_id);
}

std::vector<size_t> Camera::ExtraParamsIdxs() const {
  return CameraModelExtraParamsIdxs(model_id);
}

double Camera::MeanFocalLength() const {
  const size_t num_focal = NumFocal(model_id);
  double sum = 0;
  for (size_t i = 0; i < num_focal; ++i)
    sum += params.at(FocalIdx(model_id, i));
  return sum / num_focal;
}

double Camera::FocalLength() const {
  DCSLAM_CHECK(NumFocal(model_id) == 1, "FocalLength(): camera model "
                                            << ModelName()
                                            << " has separate fx, fy");
  return params.at(FocalIdx(model_id, 0));
}

double Camera::FocalLengthX() const { return params.at(FocalIdx(model_id, 0)); }

double Camera::FocalLengthY() const { return params.at(FocalIdx(model_id, 1)); }

void Camera::SetFocalLength(double focal_length) {
  const size_t num_focal = NumFocal(model_id);
  for (size_t i = 0; i < num_focal; ++i) {
    params.at(FocalIdx(model_id, i)) = focal_length;
  }
}

void Camera::SetFocalLengthX(double focal_length_x) {
  DCSLAM_CHECK(NumFocal(model_id) == 2, "SetFocalLengthX(): camera model "
                                            << ModelName()
                                            << " has a single focal");
  params.at(FocalIdx(model_id, 0)) = focal_length_x;
}

void Camera::SetFocalLengthY(double focal_length_y) {
  DCSLAM_CHECK(NumFocal(model_id) == 2, "SetFocalLengthY(): camera model "
                                            << ModelName()
                                            << " has a single focal");
  params.at(FocalIdx(model_id, 1)) = focal_length_y;
}

double Camera::PrincipalPointX() const {
  return params.at(PrincipalIdx(model_id, 0));
}

double Camera::PrincipalPointY() const {
  return params.at(PrincipalIdx(model_id, 1));
}

void Camera::SetPrincipalPointX(double cx) {
  params.at(PrincipalIdx(model_id, 0)) = cx;
}

void Camera::SetPrincipalPointY(double cy) {
  params.at(PrincipalIdx(model_id, 1)) = cy;
}

Eigen::Matrix3d Camera::CalibrationMatrix() const {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = FocalLengthX();
  K(1, 1) = FocalLengthY();
  K(0, 2) = PrincipalPointX();
  K(1, 2) = PrincipalPointY();
  return K;
}

Eigen::Vector2d Camera::ImgFromCam(const Eigen::Vector3d& cam_point) const {
  return CameraModelImgFromCam(model_id, params, cam_point);
}

Eigen::Vector2d Camera::CamFromImg(const Eigen::Vector2d& image_point) const {
  return CameraModelCamFromImg(model_id, params, image_point).head<2>();
}

double Camera::CamFromImgThreshold(double pixel_threshold) const {
  return CameraModelCamFromImgThreshold(model_id, params, pixel_threshold);
}

void Camera::Rescale(double scale) {
  DCSLAM_CHECK(scale > 0, "Camera::Rescale: scale must be > 0, got " << scale);
  const double new_width = std::round(scale * width);
  const double new_height = std::round(scale * height);
  Rescale(static_cast<size_t>(new_width), static_cast<size_t>(new_height));
}

void Camera::Rescale(size_t new_width, size_t new_height) {
  DCSLAM_CHECK(width > 0 && height > 0,
               "Camera::Rescale: camera has no image size");
  const double scale_x = static_cast<double>(new_width) / width;
  const double scale_y = static_cast<double>(new_height) / height;
  width = new_width;
  height = new_height;
  SetPrincipalPointX(scale_x * PrincipalPointX());
  SetPrincipalPointY(scale_y * PrincipalPointY());
  if (NumFocal(model_id) == 1) {
    SetFocalLength((scale_x + scale_y) / 2.0 * FocalLength());
  } else {
    SetFocalLengthX(scale_x * FocalLengthX());
    SetFocalLengthY(scale_y * FocalLengthY());
  }
}

bool Camera::operator==(const Camera& other) const {
  return camera_id == other.camera_id && model_id == other.model_id &&
         width == other.width && height == other.height &&
         params == other.params &&
         has_prior_focal_length == other.has_prior_focal_length;
}

std::ostream& operator<<(std::ostream& stream, const Camera& camera) {
  const bool known = ExistsCameraModelWithId(camera.model_id);
  stream << "Camera(camera_id=";
  if (camera.camera_id == kInvalidCameraId) {
    stream << "Invalid";
  } else {
    stream << camera.camera_id;
  }
  stream << ", model=" << (known ? camera.ModelName() : "Invalid")
         << ", width=" << camera.width << ", height=" << camera.height
         << ", params=[" << camera.ParamsToString() << "] ("
         << (known ? camera.ParamsInfo() : "?") << "))";
  return stream;
}

}  // namespace dcslam
