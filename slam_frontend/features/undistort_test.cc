#include "slam_frontend/features/undistort.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

TEST(UndistortKeypoints, OpenCvCameraRoundTripsThroughImgFromCam) {
  Camera camera = Camera::CreateFromModelName(1, "OPENCV", 500, 640, 480);
  // fx, fy, cx, cy, k1, k2, p1, p2: strong enough to move corners by pixels.
  camera.params = {510.0, 505.0, 322.5, 238.0, -0.25, 0.08, 1e-3, -8e-4};
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-0.55, 0.55), v(-0.42, 0.42);
  std::vector<OrbKeypoint> kps;
  std::vector<Eigen::Vector2d> expected;
  double max_shift = 0.0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d ray(u(rng), v(rng), 1.0);
    OrbKeypoint kp;
    kp.pt = camera.ImgFromCam(ray).cast<float>();
    kps.push_back(kp);
    expected.emplace_back(510.0 * ray.x() + 322.5, 505.0 * ray.y() + 238.0);
    max_shift =
        std::max(max_shift, (expected.back() - kp.pt.cast<double>()).norm());
  }
  const std::vector<Eigen::Vector2f> out = UndistortKeypoints(camera, kps);
  ASSERT_EQ(out.size(), kps.size());
  double max_error = 0.0;
  for (size_t i = 0; i < out.size(); ++i) {
    max_error =
        std::max(max_error, (out[i].cast<double>() - expected[i]).norm());
  }
  EXPECT_GT(max_shift, 5.0);   // The distortion matters...
  EXPECT_LT(max_error, 2e-3);  // ... and is undone (float output).
}

TEST(UndistortKeypoints, IdentityForPinhole) {
  const Camera camera =
      Camera::CreateFromModelName(1, "PINHOLE", 400, 640, 360);
  std::vector<OrbKeypoint> kps(3);
  kps[0].pt = Eigen::Vector2f(0.5f, 0.5f);
  kps[1].pt = Eigen::Vector2f(123.25f, 77.75f);
  kps[2].pt = Eigen::Vector2f(639.5f, 359.5f);
  const std::vector<Eigen::Vector2f> out = UndistortKeypoints(camera, kps);
  for (size_t i = 0; i < kps.size(); ++i) EXPECT_EQ(out[i], kps[i].pt);
}

TEST(UndistortKeypoints, RejectsInvalidCamera) {
  Camera camera = Camera::CreateFromModelName(1, "OPENCV", 500, 640, 480);
  camera.params.pop_back();
  EXPECT_THROW(UndistortKeypoints(camera, {}), Error);
}

}  // namespace
}  // namespace dcslam
