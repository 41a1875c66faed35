// The localization_mapper stage as a function, so the dcslam command and
// the dual_mapper pipeline run the same code: stereo SLAM of the dataset's
// cam0/cam1 into the workspace.
#pragma once

#include <string>

#include "colmap_ext/util/json.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/localization/localization_mapper.h"

namespace dcslam {

struct LocalizationStageOptions {
  LocalizationMapperOptions mapper;
  std::string vocabulary_path;  // Empty: the bundled vocabulary.
  double max_stereo_time_difference_ms = 1.0;
  void Check() const;
};

// Claims the outputs first (refused without overwrite if they exist), maps,
// writes the outputs. Returns the report for reports/localization_mapper.json
// (the caller writes it, with its options).
Json RunLocalizationStage(const Workspace& workspace,
                          const std::string& dataset_path,
                          LocalizationStageOptions options);

}  // namespace dcslam
