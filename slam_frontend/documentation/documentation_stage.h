// The documentation_mapper stage as a function, so the dcslam command and
// the dual_mapper pipeline run the same code: trajectory-guided monocular
// SLAM of the dataset's cam2 into a workspace that has the localization.
#pragma once

#include <optional>
#include <string>

#include "colmap_ext/util/json.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/documentation/documentation_mapper.h"
#include "slam_frontend/documentation/documentation_output.h"

namespace dcslam {

struct DocumentationStageOptions {
  DocumentationMapperOptions mapper = DefaultStageMapperOptions();
  DocumentationOutputOptions output;
  std::string vocabulary_path;  // Empty: the bundled vocabulary.
  // Clock offset (documentation time + offset = localization time); unset:
  // time_offset_prior_s of cam2/sensor.yaml.
  std::optional<double> time_offset_s;
  void Check() const;
  // The mapper defaults of the command: 2000 features per image.
  static DocumentationMapperOptions DefaultStageMapperOptions();
};

// Parses a --Documentation.time_offset_s value ("" = unset); throws
// dcslam::Error for anything but a finite number of seconds below an hour.
std::optional<double> ParseTimeOffsetSeconds(const std::string& text);

// Claims the outputs first, maps, writes the outputs. Returns the report
// for reports/documentation_mapper.json (the caller writes it).
Json RunDocumentationStage(const Workspace& workspace,
                           const std::string& dataset_path,
                           const DocumentationStageOptions& options);

}  // namespace dcslam
