// The unified-map stages as functions, so each dcslam command and the
// dual_mapper pipeline run the same code. Each reads the workspace the
// stage before left and adds its own outputs:
//   fragment_aligner      -> unified/aligned/  (all fragments, world frame)
//   fragment_linker       -> unified/linked/   (+ cross-fragment database
//                                                matches and geometries)
//   dual_bundle_adjuster  -> sparse/0/, documentation/trajectory.txt
// Each returns its report (the caller writes it with its options).
#pragma once

#include <string>

#include "colmap_ext/util/json.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/linking/fragment_linker.h"
#include "slam_frontend/linking/link_pairs.h"
#include "slam_frontend/optimization/dual_bundle_adjuster.h"
#include "slam_frontend/unified/fragment_aligner.h"
#include "slam_frontend/unified/unified_inputs.h"

namespace dcslam {

struct FragmentLinkerStageOptions {
  FragmentLinkerOptions linker;
  LinkPairOptions pairs;
  // The linker links groups of images. A fragment tracks its passes one
  // after the other and never closes loops, so the ground a later pass sees
  // again gets new landmarks: each fragment is split into groups of this
  // many seconds (0: whole fragments) so those are linked too.
  double chunk_s = 4.0;
  void Check() const;
};

// The linker's groups (see FragmentLinkerStageOptions::chunk_s): untracked
// images keep their own groups.
std::map<image_t, int64_t> LinkGroups(const UnifiedInputs& inputs,
                                      double chunk_s);

struct DualBundleAdjusterStageOptions {
  DualBundleAdjusterOptions adjuster = DefaultAdjusterOptions();
  // Images of sparse/0 need this many observations after the adjustment.
  int min_image_observations = 15;
  void Check() const;
  // The calibration in sensor.yaml is trusted: intrinsics are held (on
  // near-planar ground the focal length trades against height). The
  // localization trajectory is refined: links between passes remove the
  // stereo drift the paper's formulation passes on to the map.
  static DualBundleAdjusterOptions DefaultAdjusterOptions();
};

std::string AlignedModelDir(const Workspace& workspace);
std::string LinkedModelDir(const Workspace& workspace);
// With DualBundleAdjuster.refine_trajectory: the corrected localization
// trajectory (TUM, world_from_cam0).
std::string RefinedTrajectoryPath(const Workspace& workspace);

// The workspace's inputs for a unified stage, with cam2/sensor.yaml of the
// dataset (which must not hold the workspace).
UnifiedInputs LoadStageInputs(const Workspace& workspace,
                              const std::string& dataset_path);

// Aligns the workspace's fragments into *model and writes unified/aligned/;
// warnings are added to inputs. Returns the report.
Json AlignModel(const Workspace& workspace,
                const FragmentAlignerOptions& options, UnifiedInputs* inputs,
                Reconstruction* model);

Json RunFragmentAlignerStage(const Workspace& workspace,
                             const std::string& dataset_path,
                             const FragmentAlignerOptions& options);

// Links `model` in place (features from the workspace database). Returns
// the report.
Json LinkModel(const Workspace& workspace, const UnifiedInputs& inputs,
               const FragmentLinkerStageOptions& options,
               Reconstruction* model);
// Records the image pairs of different fragments that share landmarks in
// the database (matches, two_view_geometries). Returns the counts.
Json WriteCrossFragmentPairs(const Workspace& workspace,
                             const UnifiedInputs& inputs,
                             const FragmentLinkerStageOptions& options,
                             const Reconstruction& model);

Json RunFragmentLinkerStage(const Workspace& workspace,
                            const std::string& dataset_path,
                            const FragmentLinkerStageOptions& options);

// The dual bundle adjustment of `model` in place with the workspace
// priors; `start` (optional) resumes from an earlier adjustment's
// estimates.
DualBundleResult AdjustModel(const UnifiedInputs& inputs,
                             const DualBundleAdjusterOptions& options,
                             const DualBundleResult* start,
                             Reconstruction* model);

// Writes sparse/0 and documentation/trajectory.txt from an adjusted model
// and returns the report (time_offset_s, T_BS_cam2, num_images,
// num_registered, num_models, the adjuster's statistics).
Json WriteAdjustedModel(const Workspace& workspace, const UnifiedInputs& inputs,
                        const DualBundleAdjusterStageOptions& options,
                        const DualBundleResult& result,
                        const Reconstruction& model);

Json RunDualBundleAdjusterStage(const Workspace& workspace,
                                const std::string& dataset_path,
                                const DualBundleAdjusterStageOptions& options);

// Workspace paths each stage claims (Workspace::ClaimOutputs).
std::vector<std::string> FragmentAlignerOutputs();
std::vector<std::string> FragmentLinkerOutputs();
std::vector<std::string> DualBundleAdjusterOutputs();

}  // namespace dcslam
