#include "slam_frontend/unified/unified_output.h"

#include <algorithm>
#include <filesystem>

#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "importers/dataset/dataset_files.h"

namespace dcslam {
namespace {

constexpr uint32_t kRigId = 1;

void DropImage(image_t image_id, Reconstruction* model) {
  Image& image = model->images.at(image_id);
  for (Point2D& p : image.points2D) {
    if (!p.HasPoint3D()) continue;
    Point3D& point = model->points3D.at(p.point3D_id);
    auto& track = point.track;
    track.erase(std::remove_if(track.begin(), track.end(),
                               [&](const TrackElement& el) {
                                 return el.image_id == image_id;
                               }),
                track.end());
    const point3D_t point_id = p.point3D_id;
    p.point3D_id = kInvalidPoint3DId;
    if (track.size() < 2) model->DeletePoint3D(point_id);
  }
  model->images.erase(image_id);
}

void AddRig(const Camera& localization_camera, const Camera& doc_camera,
            const Rigid3d& cam0_from_cam2, Reconstruction* model) {
  model->cameras[localization_camera.camera_id] = localization_camera;
  Rig rig;
  rig.rig_id = kRigId;
  rig.ref_sensor.type = SensorType::kCamera;
  rig.ref_sensor.id = localization_camera.camera_id;
  RigSensor doc;
  doc.type = SensorType::kCamera;
  doc.id = doc_camera.camera_id;
  doc.has_pose = true;
  doc.sensor_from_rig = cam0_from_cam2.Inverse();
  rig.sensors.push_back(doc);
  model->rigs[kRigId] = rig;
  for (const auto& [id, image] : model->images) {
    Frame frame;
    frame.frame_id = id;
    frame.rig_id = kRigId;
    frame.rig_from_world = cam0_from_cam2 * image.cam_from_world;
    frame.data.push_back({SensorType::kCamera, image.camera_id, id});
    model->frames[id] = frame;
  }
}

}  // namespace

UnifiedModelResult UnifiedModel(const Reconstruction& adjusted,
                                const Camera& localization_camera,
                                const Rigid3d& cam0_from_cam2,
                                int min_observations) {
  UnifiedModelResult result;
  result.model = adjusted;
  Reconstruction& model = result.model;
  model.rigs.clear();
  model.frames.clear();
  for (const auto& [id, image] : adjusted.images) {
    if (static_cast<int>(image.NumPoints3D()) < min_observations) {
      result.dropped.push_back(id);
    }
  }
  for (const image_t id : result.dropped) DropImage(id, &model);
  DCSLAM_CHECK(model.cameras.size() == 1, "the adjusted model has "
                                              << model.cameras.size()
                                              << " cameras; expected the "
                                                 "documentation camera only");
  const Camera doc_camera = model.cameras.begin()->second;
  DCSLAM_CHECK(doc_camera.camera_id != localization_camera.camera_id,
               "the documentation and localization cameras share id "
                   << doc_camera.camera_id);
  AddRig(localization_camera, doc_camera, cam0_from_cam2, &model);
  return result;
}

void WriteModelReplacing(const Reconstruction& model, const std::string& dir) {
  std::filesystem::remove_all(dir);
  CreateDirs(dir);
  WriteModel(model, dir);
}

void WriteUnifiedModel(const Workspace& workspace, const Reconstruction& model,
                       const std::map<image_t, int64_t>& timestamps_ns) {
  WriteModelReplacing(model, workspace.UnifiedModelDir());
  std::vector<TimedPose> poses;
  for (const auto& [id, image] : model.images) {
    const auto it = timestamps_ns.find(id);
    DCSLAM_CHECK(it != timestamps_ns.end(),
                 "image " << image.name << " has no timestamp");
    poses.push_back({it->second, image.cam_from_world.Inverse()});
  }
  std::sort(poses.begin(), poses.end(),
            [](const TimedPose& a, const TimedPose& b) {
              return a.timestamp_ns < b.timestamp_ns;
            });
  CreateDirs(JoinPaths(workspace.path(), "documentation"));
  WriteTumTrajectory(workspace.DocumentationTrajectoryPath(), poses);
}

}  // namespace dcslam
