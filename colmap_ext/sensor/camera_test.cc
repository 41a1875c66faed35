#include "colmap_ext/sensor/camera.h"

#include <gtest/gtest.h>

#include <sstream>

namespace dcslam {
namespace {

TEST(Camera, Defaults) {
  const Camera camera;
  EXPECT_EQ(camera.camera_id, kInvalidCameraId);
  EXPECT_EQ(camera.model_id, CameraModelId::kInvalid);
  EXPECT_EQ(camera.width, 0u);
  EXPECT_EQ(camera.height, 0u);
  EXPECT_TRUE(camera.params.empty());
  EXPECT_FALSE(camera.has_prior_focal_length);
  EXPECT_FALSE(camera.VerifyParams());
  EXPECT_EQ(camera.ModelName(), "");
}

TEST(Camera, CreateFromModelIdAndName) {
  const Camera camera =
      Camera::CreateFromModelId(3, CameraModelId::kOpenCV, 800, 640, 480);
  EXPECT_EQ(camera.camera_id, 3u);
  EXPECT_EQ(camera.ModelName(), "OPENCV");
  EXPECT_EQ(camera.ParamsInfo(), "fx, fy, cx, cy, k1, k2, p1, p2");
  EXPECT_EQ(camera.params,
            (std::vector<double>{800, 800, 320, 240, 0, 0, 0, 0}));
  EXPECT_TRUE(camera.VerifyParams());
  EXPECT_EQ(Camera::CreateFromModelName(3, "OPENCV", 800, 640, 480), camera);
  EXPECT_THROW(Camera::CreateFromModelName(1, "NOPE", 1, 2, 2), Error);
  EXPECT_THROW(Camera::CreateFromModelId(1, CameraModelId::kInvalid, 1, 2, 2),
               Error);
}

TEST(Camera, FocalAndPrincipalPointAccessors) {
  Camera simple =
      Camera::CreateFromModelId(1, CameraModelId::kSimpleRadial, 500, 64, 48);
  EXPECT_EQ(simple.FocalLength(), 500);
  EXPECT_EQ(simple.FocalLengthX(), 500);
  EXPECT_EQ(simple.FocalLengthY(), 500);
  EXPECT_EQ(simple.MeanFocalLength(), 500);
  EXPECT_THROW(simple.SetFocalLengthX(1), Error);
  simple.SetFocalLength(420);
  EXPECT_EQ(simple.params[0], 420);

  Camera pinhole =
      Camera::CreateFromModelId(1, CameraModelId::kPinhole, 500, 64, 48);
  pinhole.SetFocalLengthX(500);
  pinhole.SetFocalLengthY(510);
  pinhole.SetPrincipalPointX(31);
  pinhole.SetPrincipalPointY(25);
  EXPECT_THROW(pinhole.FocalLength(), Error);
  EXPECT_EQ(pinhole.MeanFocalLength(), 505);
  EXPECT_EQ(pinhole.params, (std::vector<double>{500, 510, 31, 25}));
  EXPECT_EQ(pinhole.PrincipalPointX(), 31);
  EXPECT_EQ(pinhole.PrincipalPointY(), 25);
  const Eigen::Matrix3d K = pinhole.CalibrationMatrix();
  EXPECT_EQ(K(0, 0), 500);
  EXPECT_EQ(K(1, 1), 510);
  EXPECT_EQ(K(0, 2), 31);
  EXPECT_EQ(K(1, 2), 25);
  EXPECT_EQ(K(2, 2), 1);
  EXPECT_EQ(pinhole.FocalLengthIdxs(), (std::vector<size_t>{0, 1}));
  EXPECT_EQ(pinhole.PrincipalPointIdxs(), (std::vector<size_t>{2, 3}));
  EXPECT_TRUE(pinhole.ExtraParamsIdxs().empty());
}

TEST(Camera, IsUndistortedUsesColmapEpsilon) {
  Camera camera =
      Camera::CreateFromModelId(1, CameraModelId::kRadial, 500, 64, 48);
  EXPECT_TRUE(camera.IsUndistorted());
  camera.params[4] = 1e-9;
  EXPECT_TRUE(camera.IsUndistorted());
  camera.params[4] = 1e-7;
  EXPECT_FALSE(camera.IsUndistorted());
  EXPECT_TRUE(Camera::CreateFromModelId(1, CameraModelId::kPinhole, 5, 6, 6)
                  .IsUndistorted());
  EXPECT_FALSE(camera.IsFisheye());
  EXPECT_TRUE(
      Camera::CreateFromModelId(1, CameraModelId::kOpenCVFisheye, 5, 6, 6)
          .IsFisheye());
}

TEST(Camera, ParamsStringRoundTrip) {
  Camera camera =
      Camera::CreateFromModelId(1, CameraModelId::kOpenCV, 500, 64, 48);
  camera.params = {512.25, 513, 31.5, 24.125, -0.1, 1e-17, 0.1, -2.5e-4};
  const std::string text = camera.ParamsToString();
  EXPECT_EQ(text, "512.25, 513, 31.5, 24.125, -0.1, 1e-17, 0.1, -0.00025");
  Camera parsed = camera;
  parsed.params.assign(8, 0);
  ASSERT_TRUE(parsed.SetParamsFromString(text));
  EXPECT_EQ(parsed.params, camera.params);
  EXPECT_FALSE(parsed.SetParamsFromString("1, 2, 3"));
  EXPECT_FALSE(parsed.SetParamsFromString("1, 2, 3, 4, 5, 6, 7, x"));
  EXPECT_EQ(parsed.params, camera.params);
}

TEST(Camera, ProjectionAndThreshold) {
  Camera camera =
      Camera::CreateFromModelId(1, CameraModelId::kSimpleRadial, 100, 64, 48);
  camera.params[3] = 0.1;
  const Eigen::Vector3d point(0.2, -0.1, 2.0);
  const Eigen::Vector2d xy = camera.ImgFromCam(point);
  // r2 = 0.0125, factor 1 + k r2 = 1.00125.
  EXPECT_NEAR(xy.x(), 32 + 100 * 0.1 * 1.00125, 1e-12);
  EXPECT_NEAR(xy.y(), 24 - 100 * 0.05 * 1.00125, 1e-12);
  const Eigen::Vector2d uv = camera.CamFromImg(xy);
  EXPECT_NEAR(uv.x(), 0.1, 1e-12);
  EXPECT_NEAR(uv.y(), -0.05, 1e-12);
  EXPECT_DOUBLE_EQ(camera.CamFromImgThreshold(4.0), 0.04);
  Camera broken = camera;
  broken.params.pop_back();
  EXPECT_THROW(broken.ImgFromCam(point), Error);
}

TEST(Camera, HasBogusParams) {
  Camera camera =
      Camera::CreateFromModelId(1, CameraModelId::kSimpleRadial, 100, 64, 48);
  EXPECT_FALSE(camera.HasBogusParams(0.1, 10, 1));
  camera.params[1] = -1;
  EXPECT_TRUE(camera.HasBogusParams(0.1, 10, 1));
}

TEST(Camera, RescaleLikeColmap) {
  Camera camera =
      Camera::CreateFromModelId(1, CameraModelId::kSimpleRadial, 100, 101, 51);
  camera.Rescale(0.5);
  // round(50.5) = 51, round(25.5) = 26; f scales by the mean ratio.
  EXPECT_EQ(camera.width, 51u);
  EXPECT_EQ(camera.height, 26u);
  const double sx = 51.0 / 101.0, sy = 26.0 / 51.0;
  EXPECT_DOUBLE_EQ(camera.params[0], 100 * (sx + sy) / 2);
  EXPECT_DOUBLE_EQ(camera.params[1], 50.5 * sx);
  EXPECT_DOUBLE_EQ(camera.params[2], 25.5 * sy);

  Camera pinhole =
      Camera::CreateFromModelId(1, CameraModelId::kPinhole, 100, 100, 50);
  pinhole.Rescale(200, 75);
  EXPECT_EQ(pinhole.params, (std::vector<double>{200, 150, 100, 37.5}));
  EXPECT_THROW(pinhole.Rescale(0.0), Error);
}

TEST(Camera, StreamOutput) {
  std::ostringstream stream;
  stream << Camera::CreateFromModelId(7, CameraModelId::kPinhole, 10, 4, 2);
  EXPECT_EQ(stream.str(),
            "Camera(camera_id=7, model=PINHOLE, width=4, height=2, "
            "params=[10, 10, 2, 1] (fx, fy, cx, cy))");
}

}  // namespace
}  // namespace dcslam
