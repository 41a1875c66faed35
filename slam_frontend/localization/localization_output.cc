#include "slam_frontend/localization/localization_output.h"

#include <set>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "importers/dataset/dataset_files.h"
#include "slam_frontend/localization/slam_database_rows.h"

namespace dcslam {
namespace {

constexpr char kTrajectoryName[] = "localization";

}  // namespace

std::vector<std::string> LocalizationOutputs() {
  return {"localization/trajectory.txt", "localization/sparse",
          "reports/localization_mapper.json"};
}

Reconstruction KeyframeModel(const Map& map, int frame_group,
                             const Camera& camera,
                             const std::map<uint64_t, image_t>& image_ids,
                             const std::map<uint64_t, std::string>& names) {
  Reconstruction model;
  model.cameras[camera.camera_id] = camera;
  std::set<uint64_t> members;
  for (const auto& keyframe : map.Keyframes()) {
    if (map.FrameGroup(keyframe->submap_id()) != frame_group) continue;
    Image image;
    image.image_id = image_ids.at(keyframe->id());
    image.name = names.at(keyframe->id());
    image.camera_id = camera.camera_id;
    image.cam_from_world = keyframe->cam_from_world;
    image.points2D.resize(keyframe->size());
    for (size_t i = 0; i < keyframe->size(); ++i) {
      image.points2D[i].xy =
          keyframe->features().keypoints[i].pt.cast<double>();
    }
    model.images[image.image_id] = std::move(image);
    members.insert(keyframe->id());
  }
  for (const auto& landmark : map.Landmarks()) {
    std::vector<TrackElement> track;
    for (const auto& [kf_id, obs] : landmark->observations()) {
      if (members.count(kf_id) == 0) continue;
      track.push_back({image_ids.at(kf_id), obs.feature});
    }
    if (track.size() < 2) continue;
    model.AddPoint3D(landmark->position, track,
                     Eigen::Matrix<uint8_t, 3, 1>::Constant(160));
  }
  model.UpdateReprojectionErrors();
  return model;
}

Json WriteLocalizationOutputs(const Workspace& workspace,
                              const Dataset& dataset,
                              const LocalizationRun& run) {
  std::lock_guard<std::mutex> lock(run.map->mutex());
  Json report = run.report;
  CreateDirs(workspace.LocalizationDir());
  WriteTumTrajectory(workspace.LocalizationTrajectoryPath(),
                     run.TrackedPoses());

  Database database(workspace.DatabasePath());
  DatabaseTransaction transaction(&database);
  const Camera left = dataset.cam0->sensor.ToColmapCamera(1);
  const Camera right = dataset.cam1->sensor.ToColmapCamera(1);
  Camera left_row = left;
  left_row.camera_id = FindOrWriteCamera(&database, left);
  const camera_t right_id = FindOrWriteCamera(&database, right);
  database.WriteSensor(SensorRow(0, "cam0", kRoleLocalizationLeft,
                                 left_row.camera_id,
                                 dataset.cam0->sensor.body_from_sensor));
  database.WriteSensor(SensorRow(1, "cam1", kRoleLocalizationRight, right_id,
                                 dataset.cam1->sensor.body_from_sensor));

  // Keyframes as COLMAP images, named relative to the dataset. A rerun
  // (--overwrite) first drops the earlier run's keyframes with their
  // features and tracks, so none is left stale.
  std::map<int64_t, size_t> image_index;
  std::set<std::string> cam0_names;
  for (size_t i = 0; i < dataset.cam0->images.size(); ++i) {
    image_index[dataset.cam0->images[i].timestamp_ns] = i;
    cam0_names.insert(dataset.cam0->ImageName(i));
  }
  for (const DatabaseImage& image : database.ReadAllImages()) {
    if (cam0_names.count(image.name)) database.DeleteImage(image.image_id);
  }
  std::map<uint64_t, image_t> image_ids;
  std::map<uint64_t, std::string> names;
  std::vector<DatabaseImageTime> times;
  std::vector<DatabaseTrackElement> tracks;
  for (const auto& keyframe : run.map->Keyframes()) {
    const auto it = image_index.find(keyframe->timestamp_ns());
    DCSLAM_CHECK(it != image_index.end(),
                 "keyframe at t=" << keyframe->timestamp_ns()
                                  << " ns has no cam0 image");
    const std::string name = dataset.cam0->ImageName(it->second);
    DatabaseImage row;
    row.name = name;
    row.camera_id = left_row.camera_id;
    const Rigid3d& pose = keyframe->cam_from_world;
    row.prior_qvec = Eigen::Vector4d(pose.rotation.w(), pose.rotation.x(),
                                     pose.rotation.y(), pose.rotation.z());
    row.prior_tvec = pose.translation;
    const image_t image_id = database.WriteImage(row);
    database.WriteKeypoints(image_id, KeypointsBlob(keyframe->features()));
    image_ids[keyframe->id()] = image_id;
    names[keyframe->id()] = name;
    times.push_back({image_id, 0, keyframe->timestamp_ns()});
    for (size_t i = 0; i < keyframe->size(); ++i) {
      const auto& landmark = keyframe->landmark(i);
      if (landmark == nullptr || landmark->bad) continue;
      tracks.push_back({landmark->id(), image_id, static_cast<point2D_t>(i)});
    }
  }
  database.WriteImageTimes(times);
  database.WriteLandmarkTracks(tracks);

  std::vector<DatabaseTrajectoryPose> poses;
  for (const FrameRecord& frame : run.frames) {
    DatabaseTrajectoryPose pose;
    pose.timestamp_ns = frame.timestamp_ns;
    pose.submap_id = frame.submap_id;
    if (frame.tracked) {
      const Rigid3d world_from_cam = frame.CamFromWorld().Inverse();
      const Eigen::Quaterniond& q = world_from_cam.rotation;
      pose.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
      pose.tvec = world_from_cam.translation;
    } else {
      pose.status = TrackingStatus::kLost;
    }
    poses.push_back(pose);
  }
  database.WriteTrajectory(kTrajectoryName, poses);
  database.WriteMetadata("localization_submaps",
                         run.report.at("submaps").Dump(0));
  transaction.Commit();

  // One model per frame group, the root's first.
  std::set<int> groups;
  for (const auto& keyframe : run.map->Keyframes()) {
    groups.insert(run.map->FrameGroup(keyframe->submap_id()));
  }
  const std::string sparse = workspace.LocalizationModelDir();
  CreateDirs(sparse);
  Json models = Json::Array();
  int k = 0;
  for (int group : groups) {
    const Reconstruction model =
        KeyframeModel(*run.map, group, left_row, image_ids, names);
    const std::string path = JoinPaths(sparse, std::to_string(k++));
    CreateDirs(path);
    WriteModel(model, path);
    Json entry = Json::Object();
    entry["path"] = path;
    entry["frame_group"] = group;
    entry["num_images"] = static_cast<int64_t>(model.images.size());
    entry["num_points3D"] = static_cast<int64_t>(model.points3D.size());
    models.push_back(entry);
  }
  report["models"] = models;
  report["trajectory_path"] = workspace.LocalizationTrajectoryPath();
  report["database_path"] = workspace.DatabasePath();
  return report;
}

Trajectory ReadLocalizationTrajectory(const std::string& database_path) {
  const Database database(database_path, OpenMode::kReadOnly);
  const std::vector<DatabaseTrajectoryPose> rows =
      database.ReadTrajectory(kTrajectoryName);
  DCSLAM_CHECK(!rows.empty(), database_path
                                  << ": no localization trajectory (run "
                                     "dcslam localization_mapper first)");
  Trajectory trajectory;
  bool gap = false;
  for (const DatabaseTrajectoryPose& row : rows) {
    if (row.status == TrackingStatus::kLost) {
      gap = !trajectory.empty();
      continue;
    }
    const Rigid3d world_from_cam(
        Eigen::Quaterniond(row.qvec(0), row.qvec(1), row.qvec(2), row.qvec(3)),
        row.tvec);
    trajectory.Add(row.timestamp_ns, world_from_cam, gap);
    gap = false;
  }
  return trajectory;
}

}  // namespace dcslam
