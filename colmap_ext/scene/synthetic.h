// Synthetic scenes with exact ground truth, in the spirit of COLMAP's
// scene/synthetic.h: a downward camera flies a lawn-mower path over points
// on a gently undulating ground. Used by tests and `dcslam
// synthetic_database` to prove the data layer against the colmap binary.
#pragma once

#include <cstdint>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction.h"

namespace dcslam {

struct SyntheticSceneOptions {
  int num_images = 18;
  int num_points = 3000;
  int num_passes = 3;         // Lawn-mower passes over the patch.
  double patch_size_m = 1.6;  // Passes overlap by ~40%.
  double height_m = 1.0;      // Camera height above ground.
  double relief_m = 0.15;     // Ground relief amplitude.
  CameraModelId camera_model = CameraModelId::kSimpleRadial;
  int width = 640;
  int height = 480;
  double focal_length_px = 500.0;
  double keypoint_noise_px = 0.0;
  int num_distractor_keypoints = 30;  // Unmatched keypoints per image.
  int min_shared_points = 15;         // Pairs with fewer get no match rows.
  uint64_t seed = 0;
  void Check() const;
};

// Ground-truth model: every point is seen by >= 2 images; points2D are in
// random order per image, distractors have no 3D point.
Reconstruction SynthesizeScene(const SyntheticSceneOptions& options);

struct SyntheticDatabaseStats {
  size_t num_images = 0;
  size_t num_matched_pairs = 0;
  size_t num_keypoints = 0;
};

// Writes the scene's camera, images (same ids), keypoints, 128-byte
// descriptors, raw matches and two_view_geometries (CALIBRATED, with E, F
// and the true relative pose) in one transaction.
SyntheticDatabaseStats WriteSyntheticDatabase(
    const Reconstruction& scene, const SyntheticSceneOptions& options,
    Database* database);

}  // namespace dcslam
