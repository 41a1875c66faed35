// The documentation SLAM system (paper Sec. "Generation of the Fragmentary
// Map", extended): monocular SLAM on the downward images in time order,
// guided by the localization trajectory, cut into fragments where tracking
// fails for good. Every tracked documentation image is a keyframe (they are
// the product and come at a few Hz), so every one has landmark
// observations in its fragment's model.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "colmap_ext/geometry/trajectory.h"
#include "colmap_ext/util/json.h"
#include "slam_frontend/documentation/doc_frame_builder.h"
#include "slam_frontend/documentation/doc_tracker.h"
#include "slam_frontend/localization/local_mapper.h"

namespace dcslam {

struct DocumentationMapperOptions {
  DocFeatureOptions features;
  DocTrackerOptions tracking;
  LocalMapperOptions mapping;
  // A bundle adjustment of each fragment when it ends.
  bool fragment_bundle_adjustment = true;
  // Rescale each ended fragment so the distance its camera travelled equals
  // the distance along the localization trajectory (paper).
  bool rescale_fragments = true;
  // Also rescale a fragment once, while it is tracked, when its camera is
  // this far (m, along the trajectory) from its first image; 0 disables.
  double early_rescale_distance_m = 0.5;
  // A frame counts as tracked with at least max(tracking's
  // min_local_map_inliers, this fraction of the feature budget) local-map
  // inliers. A frame that is nearly dark still has a few hundred weak
  // features, and accepting it on 30 chance inliers corrupts the fragment.
  double min_inlier_fraction = 0.05;
  bool show_progress = true;
  void Check() const;
};

// The tracker options the mapper runs with (min_inlier_fraction applied).
DocTrackerOptions ResolvedTrackerOptions(
    const DocumentationMapperOptions& options);

// Fills mapping options that differ for the monocular documentation map
// (young-landmark rule, no keyframe culling).
DocumentationMapperOptions DefaultDocumentationMapperOptions();

// One documentation image as given to the mapper.
struct DocImageInput {
  int64_t timestamp_ns = 0;  // Documentation clock.
  std::string path;          // Readable file.
  std::string name;          // Relative to the dataset (database name).
};

// One image's outcome.
struct DocImageRecord {
  uint64_t index = 0;
  int64_t timestamp_ns = 0;
  std::string name;
  int num_features = 0;
  std::shared_ptr<const FrameFeatures> features;  // Empty if unreadable.
  bool tracked = false;
  int fragment_id = -1;
  std::shared_ptr<const Keyframe> keyframe;  // Set when tracked.
  int num_inliers = 0;
  std::string untracked_reason;  // Set when not tracked.
};

struct FragmentRecord {
  int id = 0;
  int submap_id = 0;  // In the run's map.
  int num_images = 0;
  int64_t start_ns = 0;
  int64_t end_ns = 0;
  // Metric scale at initialization: predicted baseline / visual baseline.
  double initial_baseline_m = 0;
  // Factors applied early (see early_rescale_distance_m) and when the
  // fragment ended (1 if not rescaled).
  bool early_rescaled = false;
  double early_scale_correction = 1;
  double scale_correction = 1;
  // Path of the predicted camera centres through the fragment's images.
  double travelled_distance_m = 0;
  std::string end_reason;
};

struct DocumentationRun {
  std::unique_ptr<Map> map;
  std::shared_ptr<const SlamCamera> camera;
  std::vector<DocImageRecord> images;
  std::vector<FragmentRecord> fragments;
  // The clock-offset prior the run used (documentation time + offset =
  // localization time); stored in cam2's dcslam_sensors row.
  int64_t time_offset_ns = 0;
  std::vector<std::string> warnings;
  Json report;
};

// `trajectory`: the localization trajectory (world_from_cam0, with
// breaks); `cam0_from_cam2` and `time_offset_ns` are the priors
// (sensor.yaml T_BS and time_offset_prior_s of cam2).
DocumentationRun RunDocumentationMapper(
    const std::vector<DocImageInput>& images, const Camera& camera,
    const Trajectory& trajectory, const Rigid3d& cam0_from_cam2,
    int64_t time_offset_ns, const Vocabulary& vocabulary,
    const DocumentationMapperOptions& options);

}  // namespace dcslam
