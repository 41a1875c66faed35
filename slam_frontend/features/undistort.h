// Keypoints through the COLMAP camera model: raw pixel -> Camera::CamFromImg
// -> the same camera's pinhole K (fx, fy, cx, cy). Identity for PINHOLE and
// SIMPLE_PINHOLE.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "colmap_ext/sensor/camera.h"
#include "slam_frontend/features/orb_extractor.h"

namespace dcslam {

// Throws dcslam::Error if the camera's parameters do not fit its model.
std::vector<Eigen::Vector2f> UndistortKeypoints(
    const Camera& camera, const std::vector<OrbKeypoint>& kps);

// The same for bare points (COLMAP pixels).
std::vector<Eigen::Vector2f> UndistortPoints(
    const Camera& camera, const std::vector<Eigen::Vector2f>& points);

}  // namespace dcslam
