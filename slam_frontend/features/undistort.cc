#include "slam_frontend/features/undistort.h"

#include "colmap_ext/util/check.h"

namespace dcslam {

std::vector<Eigen::Vector2f> UndistortPoints(
    const Camera& camera, const std::vector<Eigen::Vector2f>& points) {
  DCSLAM_CHECK(camera.VerifyParams(), "UndistortKeypoints: camera "
                                          << camera.camera_id << " ("
                                          << camera.ModelName()
                                          << ") has invalid parameters");
  if (camera.model_id == CameraModelId::kPinhole ||
      camera.model_id == CameraModelId::kSimplePinhole) {
    return points;  // Exactly, not up to round-off.
  }
  const double fx = camera.FocalLengthX(), fy = camera.FocalLengthY();
  const double cx = camera.PrincipalPointX(), cy = camera.PrincipalPointY();
  std::vector<Eigen::Vector2f> out;
  out.reserve(points.size());
  for (const Eigen::Vector2f& p : points) {
    const Eigen::Vector2d n = camera.CamFromImg(p.cast<double>());
    out.emplace_back(static_cast<float>(fx * n.x() + cx),
                     static_cast<float>(fy * n.y() + cy));
  }
  return out;
}

std::vector<Eigen::Vector2f> UndistortKeypoints(
    const Camera& camera, const std::vector<OrbKeypoint>& kps) {
  std::vector<Eigen::Vector2f> points;
  points.reserve(kps.size());
  for (const OrbKeypoint& kp : kps) points.push_back(kp.pt);
  return UndistortPoints(camera, points);
}

}  // namespace dcslam
