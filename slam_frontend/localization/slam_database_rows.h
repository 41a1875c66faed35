// Database rows shared by the SLAM output writers (localization and
// documentation): feature blobs, dcslam_sensors rows and camera reuse.
#pragma once

#include <string>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/scene/database.h"
#include "slam_frontend/map/frame.h"

namespace dcslam {

// x, y, scale (pyramid scale of the detection), orientation (radians).
FeatureKeypointsBlob KeypointsBlob(const FrameFeatures& features);

// One row per keypoint: the 32 bytes of the 256-bit ORB descriptor in
// memory order (little-endian words, so bit i is bit i % 8 of byte i / 8).
FeatureDescriptorsBlob DescriptorsBlob(const FrameFeatures& features);

// The dcslam_sensors row of a camera; stores sensor_from_body.
DatabaseSensor SensorRow(sensor_t id, const std::string& name,
                         const std::string& role, camera_t camera_id,
                         const Rigid3d& body_from_sensor);

// Finds the camera row already describing `camera`, or adds one.
camera_t FindOrWriteCamera(Database* database, const Camera& camera);

}  // namespace dcslam
