// Writes a localization run into the workspace: the TUM trajectory, the
// database entries (cameras, keyframe images with keypoints, image times,
// the per-frame trajectory, landmark tracks) and one COLMAP model of the
// keyframes per consistent frame group (localization/sparse/<k>/).
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"
#include "exporters/workspace/workspace.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/localization/localization_mapper.h"

namespace dcslam {

// Workspace paths this command claims (Workspace::ClaimOutputs).
std::vector<std::string> LocalizationOutputs();

// The keyframes of one frame group as a COLMAP model; image ids from
// `image_ids` (keyframe id -> database image id). Landmarks seen by at
// least two of its keyframes become points.
Reconstruction KeyframeModel(const Map& map, int frame_group,
                             const Camera& camera,
                             const std::map<uint64_t, image_t>& image_ids,
                             const std::map<uint64_t, std::string>& names);

// The localization trajectory the documentation stages use, from the
// workspace database: tracked frames only, with a break after every lost
// span so nothing is interpolated across it. Throws if there is none.
Trajectory ReadLocalizationTrajectory(const std::string& database_path);

// Returns run.report extended with what was written.
Json WriteLocalizationOutputs(const Workspace& workspace,
                              const Dataset& dataset,
                              const LocalizationRun& run);

}  // namespace dcslam
