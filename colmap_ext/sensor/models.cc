// Runtime dispatch over the camera models. Kept out of the header so that
// only this translation unit instantiates every model for double.
#include "colmap_ext/sensor/models.h"

namespace dcslam {
namespace {

template <size_t N>
std::vector<size_t> ToVector(const std::array<size_t, N>& idxs) {
  return std::vector<size_t>(idxs.begin(), idxs.end());
}

template <typename Model>
void CheckNumParams(const std::vector<double>& params) {
  DCSLAM_CHECK(params.size() == Model::num_params,
               "Camera model " << Model::name << " expects "
                               << Model::num_params << " parameters ("
                               << Model::params_info << "), got "
                               << params.size());
}

}  // namespace

bool ExistsCameraModelWithId(CameraModelId model_id) {
  switch (model_id) {
#define DCSLAM_CAMERA_MODEL_CASE(Model) case Model::model_id:
    DCSLAM_CAMERA_MODEL_CASES
#undef DCSLAM_CAMERA_MODEL_CASE
    return true;
    default:
      return false;
  }
}

bool ExistsCameraModelWithName(const std::string& model_name) {
  return CameraModelNameToId(model_name) != CameraModelId::kInvalid;
}

std::string CameraModelIdToName(CameraModelId model_id) {
  if (!ExistsCameraModelWithId(model_id)) return "";
  return VisitCameraModel(
      model_id, [](auto model) { return std::string(decltype(model)::name); });
}

CameraModelId CameraModelNameToId(const std::string& model_name) {
#define DCSLAM_CAMERA_MODEL_CASE(Model) \
  if (model_name == Model::name) return Model::model_id;
  DCSLAM_CAMERA_MODEL_CASES
#undef DCSLAM_CAMERA_MODEL_CASE
  return CameraModelId::kInvalid;
}

std::string CameraModelParamsInfo(CameraModelId model_id) {
  if (!ExistsCameraModelWithId(model_id)) return "";
  return VisitCameraModel(model_id, [](auto model) {
    return std::string(decltype(model)::params_info);
  });
}

bool CameraModelVerifyParams(CameraModelId model_id,
                             const std::vector<double>& params) {
  return ExistsCameraModelWithId(model_id) &&
         static_cast<int>(params.size()) == CameraModelNumParams(model_id);
}

int CameraModelNumParams(CameraModelId model_id) {
  return VisitCameraModel(model_id, [](auto model) {
    return static_cast<int>(decltype(model)::num_params);
  });
}

bool CameraModelIsFisheye(CameraModelId model_id) {
  return VisitCameraModel(
      model_id, [](auto model) { return decltype(model)::is_fisheye; });
}

std::vector<double> CameraModelInitializeParams(CameraModelId model_id,
                                                double focal_length,
                                                size_t width, size_t height) {
  return VisitCameraModel(model_id, [&](auto model) {
    return decltype(model)::InitializeParams(focal_length, width, height);
  });
}

std::vector<size_t> CameraModelFocalLengthIdxs(CameraModelId model_id) {
  return VisitCameraModel(model_id, [](auto model) {
    return ToVector(decltype(model)::focal_length_idxs);
  });
}

std::vector<size_t> CameraModelPrincipalPointIdxs(CameraModelId model_id) {
  return VisitCameraModel(model_id, [](auto model) {
    return ToVector(decltype(model)::principal_point_idxs);
  });
}

std::vector<size_t> CameraModelExtraParamsIdxs(CameraModelId model_id) {
  return VisitCameraModel(model_id, [](auto model) {
    return ToVector(decltype(model)::extra_params_idxs);
  });
}

bool CameraModelHasBogusParams(CameraModelId model_id,
                               const std::vector<double>& params, size_t width,
                               size_t height, double min_focal_length_ratio,
                               double max_focal_length_ratio,
                               double max_extra_param) {
  return VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    CheckNumParams<Model>(params);
    const double cx = params[Model::principal_point_idxs[0]];
    const double cy = params[Model::principal_point_idxs[1]];
    if (cx < 0 || cx > width || cy < 0 || cy > height) return true;
    const double inv_max_size = 1.0 / std::max(width, height);
    for (const size_t idx : Model::focal_length_idxs) {
      const double ratio = params[idx] * inv_max_size;
      if (ratio < min_focal_length_ratio || ratio > max_focal_length_ratio) {
        return true;
      }
    }
    for (const size_t idx : Model::extra_params_idxs) {
      if (std::abs(params[idx]) > max_extra_param) return true;
    }
    return false;
  });
}

Eigen::Vector2d CameraModelImgFromCam(CameraModelId model_id,
                                      const std::vector<double>& params,
                                      const Eigen::Vector3d& cam_point) {
  return VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    CheckNumParams<Model>(params);
    Eigen::Vector2d image_point;
    Model::ImgFromCam(params.data(), cam_point.x(), cam_point.y(),
                      cam_point.z(), &image_point.x(), &image_point.y());
    return image_point;
  });
}

Eigen::Vector3d CameraModelCamFromImg(CameraModelId model_id,
                                      const std::vector<double>& params,
                                      const Eigen::Vector2d& image_point) {
  return VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    CheckNumParams<Model>(params);
    Eigen::Vector3d cam_point;
    Model::CamFromImg(params.data(), image_point.x(), image_point.y(),
                      &cam_point.x(), &cam_point.y(), &cam_point.z());
    return cam_point;
  });
}

double CameraModelCamFromImgThreshold(CameraModelId model_id,
                                      const std::vector<double>& params,
                                      double pixel_threshold) {
  return VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    CheckNumParams<Model>(params);
    return Model::CamFromImgThreshold(params.data(), pixel_threshold);
  });
}

}  // namespace dcslam
