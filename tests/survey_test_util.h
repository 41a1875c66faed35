// Shared by the integration tests that read the tiny survey and a workspace
// mapped from it (CTest fixtures): environment paths and the survey's
// documentation images with their true poses.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <map>
#include <string>

#include "importers/dataset/dataset.h"

namespace dcslam {

inline std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

// The tiny survey with its documentation camera: image name -> timestamp,
// timestamp -> true world_from_cam2.
struct DocumentationTruth {
  Dataset dataset;
  std::map<std::string, int64_t> time_of;
  std::map<int64_t, Rigid3d> world_from_cam;
};

inline DocumentationTruth LoadDocumentationTruth(const std::string& survey) {
  DocumentationTruth truth;
  DatasetOptions options;
  options.require_documentation = true;
  truth.dataset = LoadDataset(survey, options);
  const CameraStream& cam2 = *truth.dataset.cam2;
  for (size_t i = 0; i < cam2.images.size(); ++i) {
    truth.time_of[cam2.ImageName(i)] = cam2.images[i].timestamp_ns;
  }
  for (const TimedPose& pose : truth.dataset.groundtruth_cam2) {
    truth.world_from_cam[pose.timestamp_ns] = pose.world_from_cam;
  }
  return truth;
}

}  // namespace dcslam
