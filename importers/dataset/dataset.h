// Loads and validates a dataset in the EuRoC/ASL-style layout documented in
// docs/dataset_format.md. Hard problems (malformed files, bad timestamps,
// resolution mismatch) throw dcslam::Error naming file and line; soft ones
// (a listed image file missing, ground truth rows not matching images) are
// collected as warnings and the affected entries dropped.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "colmap_ext/util/json.h"
#include "importers/dataset/dataset_files.h"
#include "importers/dataset/sensor_config.h"

namespace dcslam {

struct CameraStream {
  std::string name;  // "cam0", "cam1", "cam2".
  SensorConfig sensor;
  std::vector<ImageEntry> images;

  // Name relative to the dataset root, as stored in COLMAP databases and
  // models: "cam2/data/DOC_00000.jpg".
  std::string ImageName(size_t index) const;
};

struct DatasetOptions {
  bool require_stereo = false;         // cam0 and cam1.
  bool require_documentation = false;  // cam2.
  bool check_image_files = true;       // Each listed file exists.
  bool check_image_size = true;        // First image of each camera.
  void Check() const {}
};

struct Dataset {
  std::string root;
  std::optional<CameraStream> cam0, cam1, cam2;
  std::vector<GroundControlPoint> gcps;     // Empty if no gcp.csv.
  std::vector<TimedPose> groundtruth_cam0;  // Empty if absent.
  std::vector<TimedPose> groundtruth_cam2;
  std::vector<std::string> warnings;

  std::string AbsolutePath(const std::string& image_name) const;
  Json Summary() const;
};

Dataset LoadDataset(const std::string& root, const DatasetOptions& options);

// Reads one camN folder (data.csv + sensor.yaml + data/).
CameraStream LoadCameraStream(const std::string& root, const std::string& name,
                              const DatasetOptions& options,
                              std::vector<std::string>* warnings);

}  // namespace dcslam
