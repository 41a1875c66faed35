// A sparse model as COLMAP stores it: cameras, registered images with their
// 2D points, and 3D points with tracks; plus the optional rigs and frames of
// COLMAP >= 3.12. Maps are ordered so files are written deterministically.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/geometry/sim3.h"
#include "colmap_ext/sensor/camera.h"
#include "colmap_ext/util/types.h"

namespace dcslam {

struct Point2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // COLMAP pixel convention.
  point3D_t point3D_id = kInvalidPoint3DId;
  bool HasPoint3D() const { return point3D_id != kInvalidPoint3DId; }
};

struct Image {
  image_t image_id = kInvalidImageId;
  std::string name;  // Relative to the image root (our DATASET folder).
  camera_t camera_id = kInvalidCameraId;
  Rigid3d cam_from_world;
  std::vector<Point2D> points2D;

  size_t NumPoints3D() const;
  Eigen::Vector3d ProjectionCenter() const {
    return cam_from_world.Inverse().translation;
  }
};

struct TrackElement {
  image_t image_id = kInvalidImageId;
  point2D_t point2D_idx = kInvalidPoint2DIdx;
};

struct Point3D {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Matrix<uint8_t, 3, 1> color = Eigen::Matrix<uint8_t, 3, 1>::Zero();
  double error = -1.0;  // Mean reprojection error in px; -1 if unknown.
  std::vector<TrackElement> track;
};

// COLMAP's sensor types: 0 CAMERA, 1 IMU.
enum class SensorType : int { kInvalid = -1, kCamera = 0, kImu = 1 };

struct RigSensor {
  SensorType type = SensorType::kCamera;
  uint32_t id = 0;
  bool has_pose = false;
  Rigid3d sensor_from_rig;
};

struct Rig {
  uint32_t rig_id = 0;
  RigSensor ref_sensor;            // Its sensor_from_rig is the identity.
  std::vector<RigSensor> sensors;  // Non-reference sensors.
};

struct FrameData {
  SensorType sensor_type = SensorType::kCamera;
  uint32_t sensor_id = 0;
  uint64_t data_id = 0;  // The image id for cameras.
};

struct Frame {
  uint32_t frame_id = 0;
  uint32_t rig_id = 0;
  Rigid3d rig_from_world;
  std::vector<FrameData> data;
};

class Reconstruction {
 public:
  std::map<camera_t, Camera> cameras;
  std::map<image_t, Image> images;  // Registered images only.
  std::map<point3D_t, Point3D> points3D;
  std::map<uint32_t, Rig> rigs;      // Optional (COLMAP >= 3.12).
  std::map<uint32_t, Frame> frames;  // Optional (COLMAP >= 3.12).

  // Adds a point, links its track's 2D points to it; returns its id (one
  // above the current maximum). Throws if a track element is invalid or
  // already observes another point.
  point3D_t AddPoint3D(const Eigen::Vector3d& xyz,
                       const std::vector<TrackElement>& track,
                       const Eigen::Matrix<uint8_t, 3, 1>& color =
                           Eigen::Matrix<uint8_t, 3, 1>::Zero());
  void DeletePoint3D(point3D_t point3D_id);

  size_t NumObservations() const;
  double MeanTrackLength() const;
  double MeanObservationsPerImage() const;
  // Recomputes every point's error from the cameras; returns the mean.
  double UpdateReprojectionErrors();

  // Changes the world frame: x_new = new_from_old * x_old, for points,
  // image poses and frames.
  void Transform(const Sim3d& new_from_old);

  // Throws dcslam::Error describing the first inconsistency: unknown
  // cameras, track elements pointing to missing images or 2D points, or
  // 2D points whose point3D_id does not list them.
  void Validate() const;

 private:
  const Point2D& ObservedPoint(const TrackElement& el) const;
};

}  // namespace dcslam
