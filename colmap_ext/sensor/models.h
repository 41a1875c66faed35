// COLMAP's camera models 0-10, reimplemented because Debian ships COLMAP 3.8
// only as a binary. Ids, names, parameter orders and formulas match COLMAP, so
// cameras.txt / cameras.bin / database.db parameters can be used unchanged.
//
// Image coordinates follow COLMAP: the top-left image corner is (0, 0), the
// centre of the top-left pixel is (0.5, 0.5). OpenCV puts pixel centres on
// integers, so OpenCV pixel (c, r) is COLMAP point (c + 0.5, r + 0.5).
//
// Every model struct provides, templated on double or ceres::Jet:
//   ImgFromCam(params, u, v, w, &x, &y): camera-frame point -> pixel (COLMAP
//       4.x form, divides by w). As in COLMAP 3.8 there is no cheirality
//       check; callers must ensure w > 0.
//   CamFromImg(params, x, y, &u, &v, &w): pixel -> point on the normalized
//       plane, w = 1 for every model (fisheye models included, as in COLMAP;
//       valid for rays up to 90 degrees off-axis). Distorted models invert
//       numerically with COLMAP's Newton iteration plus one polishing step
//       (see IterativeUndistortion).
//   Distortion(extra_params, u, v, &du, &dv): the additive distortion COLMAP
//       applies on the normalized plane (fisheye models: on the equidistant
//       "theta" plane, as COLMAP >= 3.9 does; the composed projection is the
//       same as in 3.8).
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "colmap_ext/util/check.h"

namespace dcslam {

enum class CameraModelId : int {
  kInvalid = -1,
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
  kOpenCVFisheye = 5,
  kFullOpenCV = 6,
  kFOV = 7,
  kSimpleRadialFisheye = 8,
  kRadialFisheye = 9,
  kThinPrismFisheye = 10,
};

namespace models_internal {

inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return ScalarPart(x.a);
}

using Jet2 = ceres::Jet<double, 2>;

// Offset Distortion(x) and the Jacobian of x + Distortion(x), by autodiff.
template <typename Model>
void DistortionAndJacobian(const Jet2* extra, const Eigen::Vector2d& x,
                           Eigen::Vector2d* dx, Eigen::Matrix2d* J) {
  const Jet2 u(x(0), 0);
  const Jet2 v(x(1), 1);
  Jet2 du, dv;
  Model::Distortion(extra, u, v, &du, &dv);
  (*dx) << du.a, dv.a;
  (*J) << du.v[0] + 1.0, du.v[1], dv.v[0], dv.v[1] + 1.0;
}

// COLMAP's (>= 3.9) Newton solve of x + Distortion(x) = x0 (x0 = *x on
// entry): autodiff Jacobian, steps clipped to max(0.1 |x|, 0.1), at most 100
// iterations, converged once |step|^2 < 1e-10.
template <typename Model>
bool NewtonUndistortion(const Jet2* extra, Eigen::Vector2d* x) {
  constexpr int kNumIterations = 100;
  constexpr double kMinStepSquaredNorm = 1e-10;
  constexpr double kRelStepRadius = 0.1;
  constexpr double kStepRadius = 0.1;
  const Eigen::Vector2d x0 = *x;
  Eigen::Vector2d dx;
  Eigen::Matrix2d J;
  for (int i = 0; i < kNumIterations; ++i) {
    DistortionAndJacobian<Model>(extra, *x, &dx, &J);
    Eigen::Vector2d step = J.partialPivLu().solve(*x + dx - x0);
    const double radius_sq =
        std::max(x->squaredNorm() * kRelStepRadius * kRelStepRadius,
                 kStepRadius * kStepRadius);
    const double step_sq = step.squaredNorm();
    if (step_sq > radius_sq) step *= std::sqrt(radius_sq / step_sq);
    *x -= step;
    if (step.squaredNorm() < kMinStepSquaredNorm) return true;
  }
  return false;
}

}  // namespace models_internal

// Shared pieces of all models (CRTP, so Model's constants are visible).
template <typename Model>
struct CameraModelBase {
  static constexpr bool is_fisheye = false;

  // COLMAP's InitializeParams: all focal lengths equal, principal point at
  // the image centre, zero distortion.
  static std::vector<double> InitializeParams(double focal_length, size_t width,
                                              size_t height) {
    std::vector<double> params(Model::num_params, 0.0);
    for (const size_t idx : Model::focal_length_idxs)
      params[idx] = focal_length;
    params[Model::principal_point_idxs[0]] = width / 2.0;
    params[Model::principal_point_idxs[1]] = height / 2.0;
    return params;
  }

  // (a, b) on the normalized or fisheye plane -> pixel.
  template <typename T>
  static void ImgFromPlane(const T* params, const T& a, const T& b, T* x,
                           T* y) {
    *x = params[Model::focal_length_idxs.front()] * a +
         params[Model::principal_point_idxs[0]];
    *y = params[Model::focal_length_idxs.back()] * b +
         params[Model::principal_point_idxs[1]];
  }

  template <typename T>
  static void PlaneFromImg(const T* params, const T& x, const T& y, T* a,
                           T* b) {
    *a = (x - params[Model::principal_point_idxs[0]]) /
         params[Model::focal_length_idxs.front()];
    *b = (y - params[Model::principal_point_idxs[1]]) /
         params[Model::focal_length_idxs.back()];
  }

  // Pixel threshold -> normalized-plane threshold (divide by mean focal).
  template <typename T>
  static T CamFromImgThreshold(const T* params, const T& threshold) {
    T mean_focal_length(0);
    for (const size_t idx : Model::focal_length_idxs) {
      mean_focal_length += params[idx];
    }
    mean_focal_length /= static_cast<double>(Model::focal_length_idxs.size());
    return threshold / mean_focal_length;
  }

  // Inverts x + Distortion(x) = (u, v) with COLMAP's Newton iteration (see
  // NewtonUndistortion) on the scalar parts; returns whether it converged.
  // Then, unlike COLMAP, one more Newton step: it takes COLMAP's residual
  // (up to ~1e-10 normalized, ~1e-8 px) to rounding level and, evaluated in
  // T, carries Jet derivatives (implicit function theorem).
  template <typename T>
  static bool IterativeUndistortion(const T* extra_params, T* u, T* v) {
    using models_internal::Jet2;
    using models_internal::ScalarPart;
    std::array<Jet2, Model::extra_params_idxs.size()> extra;
    for (size_t i = 0; i < extra.size(); ++i) {
      extra[i] = Jet2(ScalarPart(extra_params[i]));
    }
    Eigen::Vector2d x(ScalarPart(*u), ScalarPart(*v));
    const bool converged =
        models_internal::NewtonUndistortion<Model>(extra.data(), &x);
    if (!converged && std::is_same_v<T, double>) {
      *u = T(x(0));
      *v = T(x(1));
      return false;
    }
    Eigen::Vector2d dx;
    Eigen::Matrix2d J;
    models_internal::DistortionAndJacobian<Model>(extra.data(), x, &dx, &J);
    const Eigen::Matrix2d J_inv = J.inverse();
    const T xu(x(0));
    const T xv(x(1));
    T du, dv;
    Model::Distortion(extra_params, xu, xv, &du, &dv);
    const T r0 = xu + du - *u;
    const T r1 = xv + dv - *v;
    *u = xu - (J_inv(0, 0) * r0 + J_inv(0, 1) * r1);
    *v = xv - (J_inv(1, 0) * r0 + J_inv(1, 1) * r1);
    return converged;
  }
};

// Pinhole projection, then additive distortion of the normalized plane.
template <typename Model>
struct PlanarDistortionModel : CameraModelBase<Model> {
  template <typename T>
  static void ImgFromCam(const T* params, T u, T v, T w, T* x, T* y) {
    const T uu = u / w;
    const T vv = v / w;
    T du, dv;
    Model::Distortion(params + Model::extra_params_idxs[0], uu, vv, &du, &dv);
    Model::ImgFromPlane(params, uu + du, vv + dv, x, y);
  }

  template <typename T>
  static void CamFromImg(const T* params, T x, T y, T* u, T* v, T* w) {
    Model::PlaneFromImg(params, x, y, u, v);
    Model::IterativeUndistortion(params + Model::extra_params_idxs[0], u, v);
    *w = T(1);
  }
};

// Equidistant fisheye projection (radius = theta = atan(r)), then additive
// distortion of that fisheye plane.
template <typename Model>
struct FisheyeDistortionModel : CameraModelBase<Model> {
  static constexpr bool is_fisheye = true;

  template <typename T>
  static void FisheyeFromNormal(const T& u, const T& v, T* uu, T* vv) {
    *uu = u;
    *vv = v;
    const T r = ceres::sqrt(u * u + v * v);
    if (r > T(std::numeric_limits<double>::epsilon())) {
      const T theta = ceres::atan(r);
      *uu *= theta / r;
      *vv *= theta / r;
    }
  }

  // Beyond 90 degrees theta*cos(theta) <= 0 and COLMAP leaves (uu, vv)
  // unscaled; we keep that behaviour.
  template <typename T>
  static void NormalFromFisheye(const T& uu, const T& vv, T* u, T* v) {
    *u = uu;
    *v = vv;
    const T theta = ceres::sqrt(uu * uu + vv * vv);
    const T theta_cos_theta = theta * ceres::cos(theta);
    if (theta_cos_theta > T(std::numeric_limits<double>::epsilon())) {
      const T scale = ceres::sin(theta) / theta_cos_theta;
      *u *= scale;
      *v *= scale;
    }
  }

  template <typename T>
  static void ImgFromCam(const T* params, T u, T v, T w, T* x, T* y) {
    T uu, vv;
    FisheyeFromNormal(T(u / w), T(v / w), &uu, &vv);
    T duu, dvv;
    Model::Distortion(params + Model::extra_params_idxs[0], uu, vv, &duu, &dvv);
    Model::ImgFromPlane(params, uu + duu, vv + dvv, x, y);
  }

  template <typename T>
  static void CamFromImg(const T* params, T x, T y, T* u, T* v, T* w) {
    T uu, vv;
    Model::PlaneFromImg(params, x, y, &uu, &vv);
    Model::IterativeUndistortion(params + Model::extra_params_idxs[0], &uu,
                                 &vv);
    NormalFromFisheye(uu, vv, u, v);
    *w = T(1);
  }
};

// Undistorted models: the pinhole projection x = f * u / w + c.
template <typename Model>
struct UndistortedModel : CameraModelBase<Model> {
  template <typename T>
  static void ImgFromCam(const T* params, T u, T v, T w, T* x, T* y) {
    *x = params[Model::focal_length_idxs.front()] * u / w +
         params[Model::principal_point_idxs[0]];
    *y = params[Model::focal_length_idxs.back()] * v / w +
         params[Model::principal_point_idxs[1]];
  }

  template <typename T>
  static void CamFromImg(const T* params, T x, T y, T* u, T* v, T* w) {
    Model::PlaneFromImg(params, x, y, u, v);
    *w = T(1);
  }
};

struct SimplePinholeCameraModel : UndistortedModel<SimplePinholeCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kSimplePinhole;
  static constexpr size_t num_params = 3;
  static constexpr const char* name = "SIMPLE_PINHOLE";
  static constexpr const char* params_info = "f, cx, cy";
  static constexpr std::array<size_t, 1> focal_length_idxs{0};
  static constexpr std::array<size_t, 2> principal_point_idxs{1, 2};
  static constexpr std::array<size_t, 0> extra_params_idxs{};
};

struct PinholeCameraModel : UndistortedModel<PinholeCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kPinhole;
  static constexpr size_t num_params = 4;
  static constexpr const char* name = "PINHOLE";
  static constexpr const char* params_info = "fx, fy, cx, cy";
  static constexpr std::array<size_t, 2> focal_length_idxs{0, 1};
  static constexpr std::array<size_t, 2> principal_point_idxs{2, 3};
  static constexpr std::array<size_t, 0> extra_params_idxs{};
};

struct SimpleRadialCameraModel
    : PlanarDistortionModel<SimpleRadialCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kSimpleRadial;
  static constexpr size_t num_params = 4;
  static constexpr const char* name = "SIMPLE_RADIAL";
  static constexpr const char* params_info = "f, cx, cy, k";
  static constexpr std::array<size_t, 1> focal_length_idxs{0};
  static constexpr std::array<size_t, 2> principal_point_idxs{1, 2};
  static constexpr std::array<size_t, 1> extra_params_idxs{3};

  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T radial = extra[0] * (u * u + v * v);
    *du = u * radial;
    *dv = v * radial;
  }
};

struct RadialCameraModel : PlanarDistortionModel<RadialCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kRadial;
  static constexpr size_t num_params = 5;
  static constexpr const char* name = "RADIAL";
  static constexpr const char* params_info = "f, cx, cy, k1, k2";
  static constexpr std::array<size_t, 1> focal_length_idxs{0};
  static constexpr std::array<size_t, 2> principal_point_idxs{1, 2};
  static constexpr std::array<size_t, 2> extra_params_idxs{3, 4};

  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T r2 = u * u + v * v;
    const T radial = extra[0] * r2 + extra[1] * r2 * r2;
    *du = u * radial;
    *dv = v * radial;
  }
};

struct OpenCVCameraModel : PlanarDistortionModel<OpenCVCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kOpenCV;
  static constexpr size_t num_params = 8;
  static constexpr const char* name = "OPENCV";
  static constexpr const char* params_info = "fx, fy, cx, cy, k1, k2, p1, p2";
  static constexpr std::array<size_t, 2> focal_length_idxs{0, 1};
  static constexpr std::array<size_t, 2> principal_point_idxs{2, 3};
  static constexpr std::array<size_t, 4> extra_params_idxs{4, 5, 6, 7};

  // extra = k1, k2, p1, p2 (Brown-Conrady, two radial terms).
  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T u2 = u * u;
    const T uv = u * v;
    const T v2 = v * v;
    const T r2 = u2 + v2;
    const T radial = extra[0] * r2 + extra[1] * r2 * r2;
    *du = u * radial + T(2) * extra[2] * uv + extra[3] * (r2 + T(2) * u2);
    *dv = v * radial + T(2) * extra[3] * uv + extra[2] * (r2 + T(2) * v2);
  }
};

struct OpenCVFisheyeCameraModel
    : FisheyeDistortionModel<OpenCVFisheyeCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kOpenCVFisheye;
  static constexpr size_t num_params = 8;
  static constexpr const char* name = "OPENCV_FISHEYE";
  static constexpr const char* params_info = "fx, fy, cx, cy, k1, k2, k3, k4";
  static constexpr std::array<size_t, 2> focal_length_idxs{0, 1};
  static constexpr std::array<size_t, 2> principal_point_idxs{2, 3};
  static constexpr std::array<size_t, 4> extra_params_idxs{4, 5, 6, 7};

  // On the fisheye plane |(u, v)| = theta: theta_d = theta (1 + k1 theta^2
  // + k2 theta^4 + k3 theta^6 + k4 theta^8).
  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T t2 = u * u + v * v;
    const T t4 = t2 * t2;
    const T t6 = t4 * t2;
    const T t8 = t4 * t4;
    const T radial =
        extra[0] * t2 + extra[1] * t4 + extra[2] * t6 + extra[3] * t8;
    *du = u * radial;
    *dv = v * radial;
  }
};

struct FullOpenCVCameraModel : PlanarDistortionModel<FullOpenCVCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kFullOpenCV;
  static constexpr size_t num_params = 12;
  static constexpr const char* name = "FULL_OPENCV";
  static constexpr const char* params_info =
      "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6";
  static constexpr std::array<size_t, 2> focal_length_idxs{0, 1};
  static constexpr std::array<size_t, 2> principal_point_idxs{2, 3};
  static constexpr std::array<size_t, 8> extra_params_idxs{4, 5, 6,  7,
                                                           8, 9, 10, 11};

  // extra = k1, k2, p1, p2, k3, k4, k5, k6 (rational radial model).
  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T u2 = u * u;
    const T uv = u * v;
    const T v2 = v * v;
    const T r2 = u2 + v2;
    const T r4 = r2 * r2;
    const T r6 = r4 * r2;
    const T radial = (T(1) + extra[0] * r2 + extra[1] * r4 + extra[4] * r6) /
                     (T(1) + extra[5] * r2 + extra[6] * r4 + extra[7] * r6);
    *du = u * radial + T(2) * extra[2] * uv + extra[3] * (r2 + T(2) * u2) - u;
    *dv = v * radial + T(2) * extra[3] * uv + extra[2] * (r2 + T(2) * v2) - v;
  }
};

// Devernay & Faugeras FOV model; COLMAP inverts it in closed form.
struct FOVCameraModel : CameraModelBase<FOVCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kFOV;
  static constexpr size_t num_params = 5;
  static constexpr const char* name = "FOV";
  static constexpr const char* params_info = "fx, fy, cx, cy, omega";
  static constexpr std::array<size_t, 2> focal_length_idxs{0, 1};
  static constexpr std::array<size_t, 2> principal_point_idxs{2, 3};
  static constexpr std::array<size_t, 1> extra_params_idxs{4};

  // COLMAP starts omega at 1e-2, not 0.
  static std::vector<double> InitializeParams(double focal_length, size_t width,
                                              size_t height) {
    std::vector<double> params =
        CameraModelBase::InitializeParams(focal_length, width, height);
    params[4] = 1e-2;
    return params;
  }

  template <typename T>
  static void ImgFromCam(const T* params, T u, T v, T w, T* x, T* y) {
    T uu, vv;
    Distortion(params + 4, T(u / w), T(v / w), &uu, &vv);
    ImgFromPlane(params, uu, vv, x, y);
  }

  template <typename T>
  static void CamFromImg(const T* params, T x, T y, T* u, T* v, T* w) {
    T uu, vv;
    PlaneFromImg(params, x, y, &uu, &vv);
    Undistortion(params + 4, uu, vv, u, v);
    *w = T(1);
  }

  // Unlike the other models this returns the distorted point itself:
  // (u, v) * atan(2 r tan(omega / 2)) / (r omega).
  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T factor = DistortionFactor(extra[0], T(u * u + v * v));
    *du = u * factor;
    *dv = v * factor;
  }

  // Inverse of Distortion: (u, v) * tan(r omega) / (2 r tan(omega / 2)).
  template <typename T>
  static void Undistortion(const T* extra, const T& u, const T& v, T* du,
                           T* dv) {
    const T factor = UndistortionFactor(extra[0], T(u * u + v * v));
    *du = u * factor;
    *dv = v * factor;
  }

 private:
  // Below this (omega^2 or r^2) COLMAP switches to second-order series to
  // avoid 0/0. Its small-omega series for Distortion is the Undistortion one
  // (omega^2 terms with flipped sign); kept as is for bit compatibility.
  static constexpr double kTaylorThreshold = 1e-4;

  template <typename T>
  static T DistortionFactor(const T& omega, const T& r2) {
    const T omega2 = omega * omega;
    if (omega2 < T(kTaylorThreshold)) {
      return (omega2 * r2) / T(3) - omega2 / T(12) + T(1);
    }
    const T tan_half = ceres::tan(omega / T(2));
    if (r2 < T(kTaylorThreshold)) {
      return (T(-2) * tan_half * (T(4) * r2 * tan_half * tan_half - T(3))) /
             (T(3) * omega);
    }
    const T r = ceres::sqrt(r2);
    return ceres::atan(r * T(2) * tan_half) / (r * omega);
  }

  template <typename T>
  static T UndistortionFactor(const T& omega, const T& r2) {
    const T omega2 = omega * omega;
    if (omega2 < T(kTaylorThreshold)) {
      return (omega2 * r2) / T(3) - omega2 / T(12) + T(1);
    }
    if (r2 < T(kTaylorThreshold)) {
      return (omega * (omega * omega * r2 + T(3))) /
             (T(6) * ceres::tan(omega / T(2)));
    }
    const T r = ceres::sqrt(r2);
    return ceres::tan(r * omega) / (r * T(2) * ceres::tan(omega / T(2)));
  }
};

struct SimpleRadialFisheyeCameraModel
    : FisheyeDistortionModel<SimpleRadialFisheyeCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kSimpleRadialFisheye;
  static constexpr size_t num_params = 4;
  static constexpr const char* name = "SIMPLE_RADIAL_FISHEYE";
  static constexpr const char* params_info = "f, cx, cy, k";
  static constexpr std::array<size_t, 1> focal_length_idxs{0};
  static constexpr std::array<size_t, 2> principal_point_idxs{1, 2};
  static constexpr std::array<size_t, 1> extra_params_idxs{3};

  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T radial = extra[0] * (u * u + v * v);
    *du = u * radial;
    *dv = v * radial;
  }
};

struct RadialFisheyeCameraModel
    : FisheyeDistortionModel<RadialFisheyeCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kRadialFisheye;
  static constexpr size_t num_params = 5;
  static constexpr const char* name = "RADIAL_FISHEYE";
  static constexpr const char* params_info = "f, cx, cy, k1, k2";
  static constexpr std::array<size_t, 1> focal_length_idxs{0};
  static constexpr std::array<size_t, 2> principal_point_idxs{1, 2};
  static constexpr std::array<size_t, 2> extra_params_idxs{3, 4};

  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T t2 = u * u + v * v;
    const T radial = extra[0] * t2 + extra[1] * t2 * t2;
    *du = u * radial;
    *dv = v * radial;
  }
};

struct ThinPrismFisheyeCameraModel
    : FisheyeDistortionModel<ThinPrismFisheyeCameraModel> {
  static constexpr CameraModelId model_id = CameraModelId::kThinPrismFisheye;
  static constexpr size_t num_params = 12;
  static constexpr const char* name = "THIN_PRISM_FISHEYE";
  static constexpr const char* params_info =
      "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1";
  static constexpr std::array<size_t, 2> focal_length_idxs{0, 1};
  static constexpr std::array<size_t, 2> principal_point_idxs{2, 3};
  static constexpr std::array<size_t, 8> extra_params_idxs{4, 5, 6,  7,
                                                           8, 9, 10, 11};

  // extra = k1, k2, p1, p2, k3, k4, sx1, sy1 (Weng et al. 1992).
  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T u2 = u * u;
    const T uv = u * v;
    const T v2 = v * v;
    const T r2 = u2 + v2;
    const T r4 = r2 * r2;
    const T r6 = r4 * r2;
    const T r8 = r6 * r2;
    const T radial =
        extra[0] * r2 + extra[1] * r4 + extra[4] * r6 + extra[5] * r8;
    *du = u * radial + T(2) * extra[2] * uv + extra[3] * (r2 + T(2) * u2) +
          extra[6] * r2;
    *dv = v * radial + T(2) * extra[3] * uv + extra[2] * (r2 + T(2) * v2) +
          extra[7] * r2;
  }
};

// X-macro over all models in id order, for code that needs one case per
// model: #define DCSLAM_CAMERA_MODEL_CASE(Model) ..., then expand
// DCSLAM_CAMERA_MODEL_CASES, then #undef DCSLAM_CAMERA_MODEL_CASE.
#define DCSLAM_CAMERA_MODEL_CASES                                    \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::SimplePinholeCameraModel)       \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::PinholeCameraModel)             \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::SimpleRadialCameraModel)        \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::RadialCameraModel)              \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::OpenCVCameraModel)              \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::OpenCVFisheyeCameraModel)       \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::FullOpenCVCameraModel)          \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::FOVCameraModel)                 \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::SimpleRadialFisheyeCameraModel) \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::RadialFisheyeCameraModel)       \
  DCSLAM_CAMERA_MODEL_CASE(::dcslam::ThinPrismFisheyeCameraModel)

// Calls visitor(Model{}) for the model with this id and returns its result;
// throws dcslam::Error for an unknown id. Typical use in a cost factory:
//   VisitCameraModel(id, [&](auto model) {
//     using Model = decltype(model);
//     return new ceres::AutoDiffCostFunction<Cost<Model>, 2,
//                                            Model::num_params>(...); });
template <typename Visitor>
decltype(auto) VisitCameraModel(CameraModelId model_id, Visitor&& visitor) {
  switch (model_id) {
#define DCSLAM_CAMERA_MODEL_CASE(Model) \
  case Model::model_id:                 \
    return visitor(Model());
    DCSLAM_CAMERA_MODEL_CASES
#undef DCSLAM_CAMERA_MODEL_CASE
    default:
      break;
  }
  DCSLAM_THROW("Unknown camera model id " << static_cast<int>(model_id));
}

// Name/id queries: unknown ids give "" / false, unknown names kInvalid.
bool ExistsCameraModelWithId(CameraModelId model_id);
bool ExistsCameraModelWithName(const std::string& model_name);
std::string CameraModelIdToName(CameraModelId model_id);
CameraModelId CameraModelNameToId(const std::string& model_name);
std::string CameraModelParamsInfo(CameraModelId model_id);
bool CameraModelVerifyParams(CameraModelId model_id,
                             const std::vector<double>& params);

// The functions below throw dcslam::Error for an unknown id, and the
// projection functions also for a parameter vector of the wrong size.
int CameraModelNumParams(CameraModelId model_id);
bool CameraModelIsFisheye(CameraModelId model_id);
std::vector<double> CameraModelInitializeParams(CameraModelId model_id,
                                                double focal_length,
                                                size_t width, size_t height);
std::vector<size_t> CameraModelFocalLengthIdxs(CameraModelId model_id);
std::vector<size_t> CameraModelPrincipalPointIdxs(CameraModelId model_id);
std::vector<size_t> CameraModelExtraParamsIdxs(CameraModelId model_id);

// COLMAP's sanity check used by the mapper: principal point outside the
// image, focal length / max(width, height) outside [min, max] ratio, or any
// |extra param| > max_extra_param.
bool CameraModelHasBogusParams(CameraModelId model_id,
                               const std::vector<double>& params, size_t width,
                               size_t height, double min_focal_length_ratio,
                               double max_focal_length_ratio,
                               double max_extra_param);

Eigen::Vector2d CameraModelImgFromCam(CameraModelId model_id,
                                      const std::vector<double>& params,
                                      const Eigen::Vector3d& cam_point);
// Returns (u, v, 1).
Eigen::Vector3d CameraModelCamFromImg(CameraModelId model_id,
                                      const std::vector<double>& params,
                                      const Eigen::Vector2d& image_point);
double CameraModelCamFromImgThreshold(CameraModelId model_id,
                                      const std::vector<double>& params,
                                      double pixel_threshold);

}  // namespace dcslam
