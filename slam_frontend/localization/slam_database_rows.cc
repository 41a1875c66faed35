#include "slam_frontend/localization/slam_database_rows.h"

#include <cmath>
#include <cstring>

namespace dcslam {

FeatureKeypointsBlob KeypointsBlob(const FrameFeatures& features) {
  FeatureKeypointsBlob blob(features.size(), 4);
  for (size_t i = 0; i < features.size(); ++i) {
    const OrbKeypoint& kp = features.keypoints[i];
    blob(i, 0) = kp.pt.x();
    blob(i, 1) = kp.pt.y();
    blob(i, 2) = kp.size / 31.f;  // Pyramid scale of the detection.
    blob(i, 3) = kp.angle_deg * static_cast<float>(M_PI / 180.0);
  }
  return blob;
}

FeatureDescriptorsBlob DescriptorsBlob(const FrameFeatures& features) {
  static_assert(sizeof(OrbDescriptor) == 32, "ORB descriptors are 256 bits");
  FeatureDescriptorsBlob blob(features.descriptors.size(),
                              sizeof(OrbDescriptor));
  for (size_t i = 0; i < features.descriptors.size(); ++i) {
    std::memcpy(blob.row(i).data(), features.descriptors[i].data(),
                sizeof(OrbDescriptor));
  }
  return blob;
}

DatabaseSensor SensorRow(sensor_t id, const std::string& name,
                         const std::string& role, camera_t camera_id,
                         const Rigid3d& body_from_sensor) {
  DatabaseSensor sensor;
  sensor.sensor_id = id;
  sensor.name = name;
  sensor.role = role;
  sensor.camera_id = camera_id;
  const Rigid3d sensor_from_body = body_from_sensor.Inverse();
  const Eigen::Quaterniond& q = sensor_from_body.rotation;
  sensor.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  sensor.tvec = sensor_from_body.translation;
  return sensor;
}

camera_t FindOrWriteCamera(Database* database, const Camera& camera) {
  for (const Camera& existing : database->ReadAllCameras()) {
    Camera probe = camera;
    probe.camera_id = existing.camera_id;
    if (probe == existing) return existing.camera_id;
  }
  return database->WriteCamera(camera);
}

}  // namespace dcslam
