// The unified model as the user gets it: sparse/0 with the documentation
// images that have enough observations (COLMAP 3.8 reads cameras, images,
// points3D; COLMAP >= 3.12 also the rig cam0 + cam2 with the estimated
// extrinsic and one frame per image holding the localization camera's pose
// at the image's estimated time), and documentation/trajectory.txt.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/sensor/camera.h"
#include "exporters/workspace/workspace.h"

namespace dcslam {

struct UnifiedModelResult {
  Reconstruction model;
  std::vector<image_t> dropped;  // Too few observations.
};

// Copies `adjusted` without images observing fewer than min_observations
// points (their observations leave the tracks; points left with fewer than
// two are deleted) and adds the rig (rig 1: cam0 = `localization_camera` as
// reference, the documentation camera with sensor_from_rig =
// cam0_from_cam2^-1) and one frame per image (frame id = image id).
UnifiedModelResult UnifiedModel(const Reconstruction& adjusted,
                                const Camera& localization_camera,
                                const Rigid3d& cam0_from_cam2,
                                int min_observations);

// Replaces the model folder `dir` (its command has claimed it) with `model`.
void WriteModelReplacing(const Reconstruction& model, const std::string& dir);

// Writes sparse/0 (replacing it) and documentation/trajectory.txt (TUM,
// world_from_cam2 on the documentation clock, `timestamps_ns`).
void WriteUnifiedModel(const Workspace& workspace, const Reconstruction& model,
                       const std::map<image_t, int64_t>& timestamps_ns);

}  // namespace dcslam
