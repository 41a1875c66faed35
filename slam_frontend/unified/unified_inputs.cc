#include "slam_frontend/unified/unified_inputs.h"

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/localization/localization_output.h"

namespace dcslam {
namespace {

DatabaseSensor DocumentationSensor(const Database& database) {
  const std::optional<DatabaseSensor> sensor =
      database.ReadSensorWithName("cam2");
  DCSLAM_CHECK(sensor && sensor->camera_id != kInvalidCameraId,
               database.path() << " has no documentation camera (cam2): run "
                                  "dcslam documentation_mapper first");
  DCSLAM_CHECK(sensor->qvec.allFinite() && sensor->tvec.allFinite(),
               database.path() << ": cam2 has no extrinsic (dcslam_sensors)");
  return *sensor;
}

DocumentationPriors ReadPriors(const DatabaseSensor& sensor,
                               const SensorConfig& config,
                               std::vector<std::string>* warnings) {
  DocumentationPriors priors;
  Rigid3d cam2_from_cam0;
  cam2_from_cam0.rotation = Eigen::Quaterniond(sensor.qvec(0), sensor.qvec(1),
                                               sensor.qvec(2), sensor.qvec(3))
                                .normalized();
  cam2_from_cam0.translation = sensor.tvec;
  priors.cam0_from_cam2 = cam2_from_cam0.Inverse();
  priors.time_offset_ns = sensor.time_offset_ns;
  if (config.time_offset_sigma_s) {
    priors.time_offset_sigma_s = *config.time_offset_sigma_s;
  } else {
    warnings->push_back("cam2/sensor.yaml has no time_offset_sigma_s; using " +
                        std::to_string(priors.time_offset_sigma_s) + " s");
  }
  if (config.extrinsic_sigma_m) {
    priors.extrinsic_sigma_m = *config.extrinsic_sigma_m;
  }
  if (config.extrinsic_sigma_deg) {
    priors.extrinsic_sigma_deg = *config.extrinsic_sigma_deg;
  }
  return priors;
}

}  // namespace

UnifiedInputs LoadUnifiedInputs(const Workspace& workspace,
                                const Dataset& dataset) {
  DCSLAM_CHECK(dataset.cam2, dataset.root << " has no documentation camera");
  const std::string path = workspace.DatabasePath();
  DCSLAM_CHECK(ExistsFile(path),
               path << " does not exist: run dcslam localization_mapper and "
                       "documentation_mapper on this workspace first");
  UnifiedInputs inputs;
  inputs.localization = ReadLocalizationTrajectory(path);
  const Database database(path, OpenMode::kReadOnly);
  const DatabaseSensor sensor = DocumentationSensor(database);
  inputs.camera = database.ReadCamera(sensor.camera_id);
  inputs.priors = ReadPriors(sensor, dataset.cam2->sensor, &inputs.warnings);
  std::map<image_t, int64_t> fragment_of;
  for (const DatabaseFragment& row : database.ReadAllFragments()) {
    if (row.fragment_id >= 0) fragment_of[row.image_id] = row.fragment_id;
  }
  for (const DatabaseImageTime& time : database.ReadAllImageTimes()) {
    if (time.sensor_id != sensor.sensor_id) continue;
    DocumentationImageInfo info;
    info.image_id = time.image_id;
    info.name = database.ReadImage(time.image_id).name;
    info.timestamp_ns = time.timestamp_ns;
    const auto it = fragment_of.find(time.image_id);
    info.group =
        it != fragment_of.end() ? it->second : UntrackedGroup(time.image_id);
    inputs.images[info.image_id] = info;
  }
  DCSLAM_CHECK(!inputs.images.empty(),
               path << " has no documentation images: run dcslam "
                       "documentation_mapper first");
  return inputs;
}

std::map<int64_t, Reconstruction> LoadFragmentModels(
    const Workspace& workspace, const UnifiedInputs& inputs) {
  std::map<int64_t, Reconstruction> models;
  for (const auto& [id, info] : inputs.images) {
    if (info.group < 0 || models.count(info.group) > 0) continue;
    const std::string dir = workspace.FragmentDir(static_cast<int>(info.group));
    DCSLAM_CHECK(IsModelDir(dir), dir << " is missing but "
                                      << workspace.DatabasePath()
                                      << " lists fragment " << info.group
                                      << ": rerun dcslam documentation_mapper");
    models[info.group] = ReadModel(dir);
  }
  return models;
}

std::map<image_t, int64_t> ImageTimestamps(const UnifiedInputs& inputs) {
  std::map<image_t, int64_t> times;
  for (const auto& [id, info] : inputs.images) times[id] = info.timestamp_ns;
  return times;
}

}  // namespace dcslam
