// dual_mapper: the whole DC-SLAM pipeline from a dataset into a workspace,
// localization_mapper, documentation_mapper, fragment_aligner, then rounds
// of fragment_linker + dual_bundle_adjuster. The first adjustment corrects
// the clock offset and the extrinsic; images the SLAM could not track are
// then placed again with them and linked once more, at a smaller search
// radius, so a prior far off costs no images.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "colmap_ext/util/json.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/documentation/documentation_stage.h"
#include "slam_frontend/localization/localization_stage.h"
#include "slam_frontend/unified/unified_stages.h"

namespace dcslam {

struct DualMapperOptions {
  LocalizationStageOptions localization;
  DocumentationStageOptions documentation;
  FragmentAlignerOptions aligner;
  FragmentLinkerStageOptions linker;
  DualBundleAdjusterStageOptions adjuster;
  // Keep the workspace's localization (trajectory, database rows) if it
  // has one instead of mapping the stereo camera again, e.g. to map the
  // documentation camera again with other options.
  bool reuse_localization = false;
  int num_rounds = 2;
  double relink_search_radius_px = 20.0;  // Rounds after the first.
  void Check() const;
};

// Every stage's outputs (stage, paths), claimed before any work starts.
std::vector<std::pair<std::string, std::vector<std::string>>>
DualMapperOutputs();

// Runs the stages into `workspace`, writing each stage's report
// (reports/<stage>.json); returns the dual_mapper report.
Json RunDualMapper(const Workspace& workspace, const std::string& dataset_path,
                   const DualMapperOptions& options);

}  // namespace dcslam
