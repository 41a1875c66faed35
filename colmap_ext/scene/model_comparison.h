// Compares an estimated model with a reference (ground truth) by image name:
// a robust Sim3 on camera centres, then position and rotation errors.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"

namespace dcslam {

struct ModelComparisonOptions {
  AlignmentModel alignment = AlignmentModel::kSim3;
  // RANSAC inlier threshold as a fraction of the reference extent.
  double max_error_fraction = 0.02;
  void Check() const;
};

// One common image: its centre mapped into the reference frame, and the
// reference's centre.
struct ComparedImage {
  std::string name;
  Eigen::Vector3d aligned_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference_center = Eigen::Vector3d::Zero();
};

struct ModelComparison {
  size_t num_reference_images = 0;
  size_t num_common_images = 0;  // Registered in both, matched by name.
  size_t num_inliers = 0;
  Sim3d reference_from_model;
  double reference_extent_m = 0.0;  // Diagonal of the centres' box.
  double position_rmse_m = 0.0;     // Over all common images.
  double position_max_m = 0.0;
  double rotation_median_deg = 0.0;
  bool aligned = false;
  std::vector<ComparedImage> images;  // Set when aligned, sorted by name.
  Json ToJson() const;
  // name,aligned_x,aligned_y,aligned_z,reference_x,reference_y,reference_z,
  // error_m.
  std::string ImagesCsv() const;
};

ModelComparison CompareModels(const Reconstruction& model,
                              const Reconstruction& reference,
                              const ModelComparisonOptions& options);

}  // namespace dcslam
