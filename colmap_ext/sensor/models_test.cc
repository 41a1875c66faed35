#include "colmap_ext/sensor/models.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace dcslam {
namespace {

constexpr double kWidth = 640;
constexpr double kHeight = 480;

// Realistic parameters per model. Fisheye / FOV focal lengths are chosen so
// that the image corners stay well inside 90 degrees off-axis.
template <typename Model>
std::vector<double> TestParams() {
  switch (Model::model_id) {
    case CameraModelId::kSimplePinhole:
      return {500, 320, 240};
    case CameraModelId::kPinhole:
      return {500, 505, 320.5, 239.5};
    case CameraModelId::kSimpleRadial:
      return {500, 321, 241, -0.1};
    case CameraModelId::kRadial:
      return {500, 321, 241, -0.12, 0.03};
    case CameraModelId::kOpenCV:
      return {500, 505, 320, 240, -0.25, 0.08, 0.001, -0.0008};
    case CameraModelId::kOpenCVFisheye:
      return {400, 402, 320, 240, 0.05, -0.01, 0.002, -0.0005};
    case CameraModelId::kFullOpenCV:
      return {500,   505,     320,  240,  -0.25, 0.08,
              0.001, -0.0008, 0.01, 0.02, 0.005, 0.001};
    case CameraModelId::kFOV:
      return {400, 402, 320, 240, 0.9};
    case CameraModelId::kSimpleRadialFisheye:
      return {400, 320, 240, 0.05};
    case CameraModelId::kRadialFisheye:
      return {400, 320, 240, 0.05, -0.01};
    case CameraModelId::kThinPrismFisheye:
      return {400,   402,     320,   240,     0.05,   -0.01,
              0.001, -0.0005, 0.002, -0.0003, 0.0005, -0.0004};
    default:
      return {};
  }
}

template <typename Model>
class CameraModelTest : public ::testing::Test {};

using AllModels = ::testing::Types<
    SimplePinholeCameraModel, PinholeCameraModel, SimpleRadialCameraModel,
    RadialCameraModel, OpenCVCameraModel, OpenCVFisheyeCameraModel,
    FullOpenCVCameraModel, FOVCameraModel, SimpleRadialFisheyeCameraModel,
    RadialFisheyeCameraModel, ThinPrismFisheyeCameraModel>;
TYPED_TEST_SUITE(CameraModelTest, AllModels);

TYPED_TEST(CameraModelTest, ParamsMatchCount) {
  using Model = TypeParam;
  const std::vector<double> params = TestParams<Model>();
  EXPECT_EQ(params.size(), Model::num_params);
  EXPECT_EQ(Model::focal_length_idxs.size() +
                Model::principal_point_idxs.size() +
                Model::extra_params_idxs.size(),
            Model::num_params);
}

// Pixel -> camera -> pixel over the whole image, borders included.
TYPED_TEST(CameraModelTest, ImgCamImgRoundTrip) {
  using Model = TypeParam;
  const std::vector<double> params = TestParams<Model>();
  double max_error = 0;
  for (double y = 0; y <= kHeight; y += 20) {
    for (double x = 0; x <= kWidth; x += 20) {
      double u, v, w, x2, y2;
      Model::CamFromImg(params.data(), x, y, &u, &v, &w);
      EXPECT_EQ(w, 1.0);
      Model::ImgFromCam(params.data(), u, v, w, &x2, &y2);
      max_error = std::max({max_error, std::abs(x2 - x), std::abs(y2 - y)});
    }
  }
  EXPECT_LT(max_error, 1e-9) << Model::name;
}

// Camera point (any depth) -> pixel -> normalized plane.
TYPED_TEST(CameraModelTest, CamImgCamRoundTrip) {
  using Model = TypeParam;
  const std::vector<double> params = TestParams<Model>();
  const double extent = Model::is_fisheye ? 1.2 : 0.6;
  double max_error = 0;
  for (double v = -0.75 * extent; v <= 0.75 * extent; v += 0.05) {
    for (double u = -extent; u <= extent; u += 0.05) {
      const double depth = 2.5;
      double x, y, u2, v2, w2;
      Model::ImgFromCam(params.data(), u * depth, v * depth, depth, &x, &y);
      Model::CamFromImg(params.data(), x, y, &u2, &v2, &w2);
      max_error = std::max({max_error, std::abs(u2 - u), std::abs(v2 - v)});
    }
  }
  EXPECT_LT(max_error, 1e-9) << Model::name;
}

TYPED_TEST(CameraModelTest, RuntimeDispatchMatchesTemplate) {
  using Model = TypeParam;
  const std::vector<double> params = TestParams<Model>();
  const Eigen::Vector3d cam_point(0.3, -0.2, 1.7);
  double x, y;
  Model::ImgFromCam(params.data(), cam_point.x(), cam_point.y(), cam_point.z(),
                    &x, &y);
  const Eigen::Vector2d xy =
      CameraModelImgFromCam(Model::model_id, params, cam_point);
  EXPECT_EQ(xy.x(), x);
  EXPECT_EQ(xy.y(), y);
  const Eigen::Vector3d uvw =
      CameraModelCamFromImg(Model::model_id, params, xy);
  EXPECT_NEAR(uvw.x(), cam_point.x() / cam_point.z(), 1e-9);
  EXPECT_NEAR(uvw.y(), cam_point.y() / cam_point.z(), 1e-9);
  EXPECT_EQ(uvw.z(), 1.0);
  std::vector<double> wrong_size = params;
  wrong_size.push_back(0);
  EXPECT_THROW(CameraModelImgFromCam(Model::model_id, wrong_size, cam_point),
               Error);
}

// Jets: the value matches the double path; derivatives w.r.t. the point and
// the first extra (else focal) parameter match central differences.
TYPED_TEST(CameraModelTest, JetMatchesDouble) {
  using Model = TypeParam;
  using Jet = ceres::Jet<double, 3>;
  const std::vector<double> params = TestParams<Model>();
  const size_t param_idx = Model::extra_params_idxs.empty()
                               ? Model::focal_length_idxs[0]
                               : Model::extra_params_idxs[0];
  std::vector<Jet> jet_params(params.begin(), params.end());
  jet_params[param_idx].v[2] = 1.0;

  // ImgFromCam, derivatives w.r.t. (u, v) and the parameter.
  const double u = 0.31, v = -0.22, w = 1.3;
  Jet jx, jy;
  Model::ImgFromCam(jet_params.data(), Jet(u, 0), Jet(v, 1), Jet(w), &jx, &jy);
  const auto project = [&](std::vector<double> p, double du, double dv) {
    Eigen::Vector2d xy;
    Model::ImgFromCam(p.data(), u + du, v + dv, w, &xy.x(), &xy.y());
    return xy;
  };
  const Eigen::Vector2d xy = project(params, 0, 0);
  // Jet division rounds differently (a * (1 / b)), hence not bitwise equal.
  EXPECT_NEAR(jx.a, xy.x(), 1e-10);
  EXPECT_NEAR(jy.a, xy.y(), 1e-10);
  const double h = 1e-6;
  const Eigen::Vector2d d_u =
      (project(params, h, 0) - project(params, -h, 0)) / (2 * h);
  const Eigen::Vector2d d_v =
      (project(params, 0, h) - project(params, 0, -h)) / (2 * h);
  std::vector<double> p_plus = params, p_minus = params;
  p_plus[param_idx] += h;
  p_minus[param_idx] -= h;
  const Eigen::Vector2d d_p =
      (project(p_plus, 0, 0) - project(p_minus, 0, 0)) / (2 * h);
  EXPECT_NEAR(jx.v[0], d_u.x(), 1e-4);
  EXPECT_NEAR(jy.v[1], d_v.y(), 1e-4);
  EXPECT_NEAR(jx.v[1], d_v.x(), 1e-4);
  EXPECT_NEAR(jx.v[2], d_p.x(), 1e-4 * std::max(1.0, std::abs(d_p.x())));
  EXPECT_NEAR(jy.v[2], d_p.y(), 1e-4 * std::max(1.0, std::abs(d_p.y())));

  // CamFromImg, derivatives w.r.t. (x, y) and the parameter.
  Jet ju, jv, jw;
  Model::CamFromImg(jet_params.data(), Jet(xy.x(), 0), Jet(xy.y(), 1), &ju, &jv,
                    &jw);
  const auto lift = [&](std::vector<double> p, double dx, double dy) {
    double uu, vv, ww;
    Model::CamFromImg(p.data(), xy.x() + dx, xy.y() + dy, &uu, &vv, &ww);
    return Eigen::Vector2d(uu, vv);
  };
  const Eigen::Vector2d uv = lift(params, 0, 0);
  EXPECT_NEAR(ju.a, uv.x(), 1e-12);
  EXPECT_NEAR(jv.a, uv.y(), 1e-12);
  EXPECT_EQ(jw.a, 1.0);
  const double hp = 1e-3;  // pixels
  const Eigen::Vector2d d_x =
      (lift(params, hp, 0) - lift(params, -hp, 0)) / (2 * hp);
  const Eigen::Vector2d d_y =
      (lift(params, 0, hp) - lift(params, 0, -hp)) / (2 * hp);
  const Eigen::Vector2d d_q =
      (lift(p_plus, 0, 0) - lift(p_minus, 0, 0)) / (2 * h);
  EXPECT_NEAR(ju.v[0], d_x.x(), 1e-7);
  EXPECT_NEAR(jv.v[1], d_y.y(), 1e-7);
  EXPECT_NEAR(ju.v[1], d_y.x(), 1e-7);
  EXPECT_NEAR(ju.v[2], d_q.x(), 1e-5 * std::max(1.0, std::abs(d_q.x())));
  EXPECT_NEAR(jv.v[2], d_q.y(), 1e-5 * std::max(1.0, std::abs(d_q.y())));
}

TYPED_TEST(CameraModelTest, Threshold) {
  using Model = TypeParam;
  const std::vector<double> params = TestParams<Model>();
  double mean_focal = 0;
  for (const size_t idx : Model::focal_length_idxs) mean_focal += params[idx];
  mean_focal /= Model::focal_length_idxs.size();
  EXPECT_DOUBLE_EQ(CameraModelCamFromImgThreshold(Model::model_id, params, 2.0),
                   2.0 / mean_focal);
}

// COLMAP's model table (src/colmap/sensor/models.h, identical in 3.8).
struct ModelRow {
  int id;
  const char* name;
  int num_params;
  const char* params_info;
  size_t num_focal;
  size_t num_extra;
};
const ModelRow kColmapTable[] = {
    {0, "SIMPLE_PINHOLE", 3, "f, cx, cy", 1, 0},
    {1, "PINHOLE", 4, "fx, fy, cx, cy", 2, 0},
    {2, "SIMPLE_RADIAL", 4, "f, cx, cy, k", 1, 1},
    {3, "RADIAL", 5, "f, cx, cy, k1, k2", 1, 2},
    {4, "OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2", 2, 4},
    {5, "OPENCV_FISHEYE", 8, "fx, fy, cx, cy, k1, k2, k3, k4", 2, 4},
    {6, "FULL_OPENCV", 12, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6", 2,
     8},
    {7, "FOV", 5, "fx, fy, cx, cy, omega", 2, 1},
    {8, "SIMPLE_RADIAL_FISHEYE", 4, "f, cx, cy, k", 1, 1},
    {9, "RADIAL_FISHEYE", 5, "f, cx, cy, k1, k2", 1, 2},
    {10, "THIN_PRISM_FISHEYE", 12,
     "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1", 2, 8},
};

TEST(CameraModels, MatchColmapTable) {
  for (const ModelRow& row : kColmapTable) {
    const auto id = static_cast<CameraModelId>(row.id);
    SCOPED_TRACE(row.name);
    EXPECT_TRUE(ExistsCameraModelWithId(id));
    EXPECT_TRUE(ExistsCameraModelWithName(row.name));
    EXPECT_EQ(CameraModelIdToName(id), row.name);
    EXPECT_EQ(CameraModelNameToId(row.name), id);
    EXPECT_EQ(CameraModelNumParams(id), row.num_params);
    EXPECT_EQ(CameraModelParamsInfo(id), row.params_info);
    const std::vector<size_t> focal = CameraModelFocalLengthIdxs(id);
    const std::vector<size_t> pp = CameraModelPrincipalPointIdxs(id);
    const std::vector<size_t> extra = CameraModelExtraParamsIdxs(id);
    ASSERT_EQ(focal.size(), row.num_focal);
    ASSERT_EQ(extra.size(), row.num_extra);
    // COLMAP's layout: focal lengths, principal point, then extras in order.
    std::vector<size_t> all = focal;
    all.insert(all.end(), pp.begin(), pp.end());
    all.insert(all.end(), extra.begin(), extra.end());
    for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i], i);
    EXPECT_EQ(all.size(), static_cast<size_t>(row.num_params));
    EXPECT_EQ(CameraModelIsFisheye(id),
              std::string(row.name).find("FISHEYE") != std::string::npos);
  }
}

TEST(CameraModels, UnknownIdsAndNames) {
  EXPECT_EQ(CameraModelNameToId("opencv"), CameraModelId::kInvalid);
  EXPECT_EQ(CameraModelNameToId("RAD_TAN_THIN_PRISM_FISHEYE"),
            CameraModelId::kInvalid);
  EXPECT_EQ(CameraModelIdToName(CameraModelId::kInvalid), "");
  EXPECT_EQ(CameraModelIdToName(static_cast<CameraModelId>(11)), "");
  EXPECT_EQ(CameraModelParamsInfo(CameraModelId::kInvalid), "");
  EXPECT_FALSE(ExistsCameraModelWithId(static_cast<CameraModelId>(11)));
  EXPECT_FALSE(CameraModelVerifyParams(CameraModelId::kInvalid, {}));
  EXPECT_THROW(CameraModelNumParams(CameraModelId::kInvalid), Error);
  EXPECT_THROW(CameraModelInitializeParams(CameraModelId::kInvalid, 1, 2, 2),
               Error);
}

TEST(CameraModels, VerifyParams) {
  EXPECT_TRUE(CameraModelVerifyParams(CameraModelId::kRadial, {1, 2, 3, 4, 5}));
  EXPECT_FALSE(CameraModelVerifyParams(CameraModelId::kRadial, {1, 2, 3, 4}));
}

TEST(CameraModels, InitializeParams) {
  using V = std::vector<double>;
  EXPECT_EQ(
      CameraModelInitializeParams(CameraModelId::kSimplePinhole, 100, 641, 480),
      (V{100, 320.5, 240}));
  EXPECT_EQ(CameraModelInitializeParams(CameraModelId::kOpenCV, 100, 640, 480),
            (V{100, 100, 320, 240, 0, 0, 0, 0}));
  EXPECT_EQ(CameraModelInitializeParams(CameraModelId::kFOV, 100, 640, 480),
            (V{100, 100, 320, 240, 1e-2}));
  EXPECT_EQ(
      CameraModelInitializeParams(CameraModelId::kRadialFisheye, 90, 64, 48),
      (V{90, 32, 24, 0, 0}));
}

TEST(CameraModels, HasBogusParams) {
  const std::vector<double> good = {500, 500, 320, 240, 0.1, 0, 0, 0};
  EXPECT_FALSE(CameraModelHasBogusParams(CameraModelId::kOpenCV, good, 640, 480,
                                         0.1, 10, 1));
  std::vector<double> bad_pp = good;
  bad_pp[2] = 641;
  EXPECT_TRUE(CameraModelHasBogusParams(CameraModelId::kOpenCV, bad_pp, 640,
                                        480, 0.1, 10, 1));
  EXPECT_TRUE(CameraModelHasBogusParams(CameraModelId::kOpenCV, good, 640, 480,
                                        1.0, 10, 1));
  std::vector<double> bad_k = good;
  bad_k[4] = -1.5;
  EXPECT_TRUE(CameraModelHasBogusParams(CameraModelId::kOpenCV, bad_k, 640, 480,
                                        0.1, 10, 1));
}

TEST(CameraModels, PinholeHandComputed) {
  const std::vector<double> params = {500, 505, 320, 240};
  const Eigen::Vector2d xy = CameraModelImgFromCam(
      CameraModelId::kPinhole, params, Eigen::Vector3d(0.1, -0.2, 2));
  EXPECT_DOUBLE_EQ(xy.x(), 345.0);
  EXPECT_DOUBLE_EQ(xy.y(), 189.5);
  // COLMAP's convention: the top-left pixel centre (0.5, 0.5) is not moved.
  const Eigen::Vector3d uvw = CameraModelCamFromImg(
      CameraModelId::kPinhole, params, Eigen::Vector2d(0.5, 0.5));
  EXPECT_DOUBLE_EQ(uvw.x(), (0.5 - 320) / 500);
  EXPECT_DOUBLE_EQ(uvw.y(), (0.5 - 240) / 505);
}

TEST(CameraModels, OpenCVHandComputed) {
  // u = 0.3, v = 0.2: r2 = 0.13, radial = -0.2 r2 + 0.05 r2^2 = -0.025155,
  // du = u radial + 2 p1 uv + p2 (r2 + 2u^2) = -0.0080465,
  // dv = v radial + 2 p2 uv + p1 (r2 + 2v^2) = -0.005061.
  const std::vector<double> params = {500,  505,  320,   240,
                                      -0.2, 0.05, 0.001, -0.002};
  const Eigen::Vector2d xy = CameraModelImgFromCam(
      CameraModelId::kOpenCV, params, Eigen::Vector3d(0.6, 0.4, 2));
  EXPECT_NEAR(xy.x(), 500 * (0.3 - 0.0080465) + 320, 1e-10);
  EXPECT_NEAR(xy.y(), 505 * (0.2 - 0.005061) + 240, 1e-10);
  const Eigen::Vector3d uvw =
      CameraModelCamFromImg(CameraModelId::kOpenCV, params, xy);
  EXPECT_NEAR(uvw.x(), 0.3, 1e-12);
  EXPECT_NEAR(uvw.y(), 0.2, 1e-12);
}

TEST(CameraModels, FisheyeAndFovHandComputed) {
  // OPENCV_FISHEYE on the x axis at 45 degrees: theta_d = t (1 + k1 t^2).
  const double t = M_PI / 4;
  const Eigen::Vector2d fisheye = CameraModelImgFromCam(
      CameraModelId::kOpenCVFisheye, {400, 410, 320, 240, 0.1, 0, 0, 0},
      Eigen::Vector3d(3, 0, 3));
  EXPECT_NEAR(fisheye.x(), 320 + 400 * t * (1 + 0.1 * t * t), 1e-10);
  EXPECT_NEAR(fisheye.y(), 240, 1e-12);
  // FOV: r_d = atan(2 r tan(omega / 2)) / omega.
  const Eigen::Vector2d fov = CameraModelImgFromCam(
      CameraModelId::kFOV, {400, 410, 320, 240, 0.9}, Eigen::Vector3d(0, 1, 2));
  EXPECT_NEAR(fov.x(), 320, 1e-12);
  EXPECT_NEAR(fov.y(), 240 + 410 * std::atan(2 * 0.5 * std::tan(0.45)) / 0.9,
              1e-10);
}

TEST(CameraModels, FovTaylorBranches) {
  // Small radius (r^2 < 1e-4) uses COLMAP's series and stays an exact inverse.
  const std::vector<double> params = {400, 400, 320, 240, 0.9};
  for (const double r : {1e-4, 0.3}) {
    const Eigen::Vector2d xy = CameraModelImgFromCam(
        CameraModelId::kFOV, params, Eigen::Vector3d(r, 0, 1));
    const Eigen::Vector3d uvw =
        CameraModelCamFromImg(CameraModelId::kFOV, params, xy);
    EXPECT_NEAR(uvw.x(), r, 1e-12) << r;
  }
  // COLMAP quirk kept for compatibility: for omega^2 < 1e-4 Distortion uses
  // the series of Undistortion (1 + omega^2 r^2 / 3 - omega^2 / 12) instead
  // of its own (1 - omega^2 r^2 / 3 + omega^2 / 12), so the round trip is
  // off by ~2 omega^2 (r^2 / 3 - 1 / 12) r.
  const double omega = 1e-3;
  const std::vector<double> small = {400, 400, 320, 240, omega};
  const double r = 0.3;
  const Eigen::Vector2d xy = CameraModelImgFromCam(CameraModelId::kFOV, small,
                                                   Eigen::Vector3d(r, 0, 1));
  EXPECT_NEAR(xy.x(),
              320 + 400 * r * (1 + omega * omega * (r * r / 3 - 1.0 / 12)),
              1e-12);
  const Eigen::Vector3d uvw =
      CameraModelCamFromImg(CameraModelId::kFOV, small, xy);
  EXPECT_NEAR(uvw.x() - r, 2 * omega * omega * (r * r / 3 - 1.0 / 12) * r,
              1e-10);
}

TEST(CameraModels, IterativeUndistortionReportsConvergence) {
  const double extra[4] = {-0.25, 0.08, 0.001, -0.0008};
  double u = 0.5, v = 0.4;
  EXPECT_TRUE(OpenCVCameraModel::IterativeUndistortion(extra, &u, &v));
}

TEST(CameraModels, VisitorAndCasesMacro) {
  int count = 0;
#define DCSLAM_CAMERA_MODEL_CASE(Model) ++count;
  DCSLAM_CAMERA_MODEL_CASES
#undef DCSLAM_CAMERA_MODEL_CASE
  EXPECT_EQ(count, 11);
  const size_t n =
      VisitCameraModel(CameraModelId::kThinPrismFisheye,
                       [](auto model) { return decltype(model)::num_params; });
  EXPECT_EQ(n, 12u);
  EXPECT_THROW(
      VisitCameraModel(CameraModelId::kInvalid, [](auto model) { return 0; }),
      Error);
}

}  // namespace
}  // namespace dcslam
