// What the unified-map stages (fragment_aligner, fragment_linker,
// dual_bundle_adjuster) read from a workspace after localization_mapper and
// documentation_mapper: the localization trajectory, the documentation
// camera, its priors (extrinsic, clock offset, their sigmas), every
// documentation image with its timestamp and fragment, and the fragment
// models.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/geometry/trajectory.h"
#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/sensor/camera.h"
#include "importers/dataset/dataset.h"

namespace dcslam {

class Workspace;

// Group of a documentation image the SLAM did not track: each is a group of
// its own, below every fragment id (those count from 0).
inline int64_t UntrackedGroup(image_t image_id) {
  return -1 - static_cast<int64_t>(image_id);
}

struct DocumentationImageInfo {
  image_t image_id = kInvalidImageId;
  std::string name;
  int64_t timestamp_ns = 0;  // Documentation clock.
  int64_t group = 0;         // Fragment id, or UntrackedGroup(image_id).
};

// The documentation camera's priors: cam0_from_cam2 as stored by
// documentation_mapper (sensor.yaml T_BS), the clock offset it mapped with,
// and the sigmas of sensor.yaml (defaults where it has none).
struct DocumentationPriors {
  Rigid3d cam0_from_cam2;
  int64_t time_offset_ns = 0;  // Documentation time + offset = localization.
  double time_offset_sigma_s = 0.1;
  double extrinsic_sigma_m = 0.02;
  double extrinsic_sigma_deg = 2.0;
};

struct UnifiedInputs {
  Trajectory localization;  // world_from_cam0, tracked frames, with breaks.
  Camera camera;            // The documentation camera (database row).
  DocumentationPriors priors;
  std::map<image_t, DocumentationImageInfo> images;  // Every cam2 image.
  std::vector<std::string> warnings;
};

// Reads the database (and `dataset`'s cam2/sensor.yaml for the sigmas).
// Throws dcslam::Error naming the file when a stage before is missing.
UnifiedInputs LoadUnifiedInputs(const Workspace& workspace,
                                const Dataset& dataset);

// fragments/<k>/ of every fragment id the database lists, by id.
std::map<int64_t, Reconstruction> LoadFragmentModels(
    const Workspace& workspace, const UnifiedInputs& inputs);

// Documentation timestamps by image id (the bundle adjuster's input).
std::map<image_t, int64_t> ImageTimestamps(const UnifiedInputs& inputs);

}  // namespace dcslam
