// The unified-map commands: fragment_aligner, fragment_linker,
// dual_bundle_adjuster and the whole pipeline, dual_mapper.
#include <cstdlib>
#include <iostream>

#include "colmap_ext/util/option_manager.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/exe/commands.h"
#include "slam_frontend/localization/vocabulary_training.h"
#include "slam_frontend/unified/dual_mapper.h"
#include "slam_frontend/unified/unified_stages.h"

namespace dcslam {

void AddFragmentAlignerOptions(OptionManager* m, FragmentAlignerOptions* o) {
  m->AddDefaultOption("FragmentAligner.min_sim3_images", &o->min_sim3_images,
                      "fewer: placed from the trajectory alone");
  m->AddDefaultOption("FragmentAligner.min_sim3_extent_m",
                      &o->min_sim3_extent_m);
  m->AddDefaultOption("FragmentAligner.max_center_error_m",
                      &o->max_center_error_m, "RANSAC inlier bound");
  m->AddDefaultOption("FragmentAligner.max_center_error_fraction",
                      &o->max_center_error_fraction, "of the extent");
  m->AddDefaultOption("FragmentAligner.axis_length_fraction",
                      &o->axis_length_fraction,
                      "axis points, as a fraction of the fragment's extent");
}

void AddFragmentLinkerOptions(OptionManager* m,
                              FragmentLinkerStageOptions* stage) {
  FragmentLinkerOptions* o = &stage->linker;
  m->AddDefaultOption("FragmentLinker.search_radius_px", &o->search_radius_px,
                      "around each landmark's projection with the aligned "
                      "pose");
  m->AddDefaultOption("FragmentLinker.max_descriptor_distance",
                      &o->max_descriptor_distance, "ORB Hamming distance");
  m->AddDefaultOption("FragmentLinker.lowe_ratio", &o->lowe_ratio);
  m->AddDefaultOption("FragmentLinker.max_reprojection_error_px",
                      &o->max_reprojection_error_px,
                      "under the validating pose");
  m->AddDefaultOption("FragmentLinker.guided_search_radius_px",
                      &o->guided_search_radius_px);
  m->AddDefaultOption("FragmentLinker.min_pose_inliers", &o->min_pose_inliers);
  m->AddDefaultOption("FragmentLinker.min_link_matches", &o->min_link_matches,
                      "validated matches a fragment pair needs to be linked");
  m->AddDefaultOption("FragmentLinker.min_registration_matches",
                      &o->min_registration_matches,
                      "observations an untracked image needs");
  m->AddDefaultOption("FragmentLinker.grid_cell_size_m", &o->grid_cell_size_m);
  m->AddDefaultOption("FragmentLinker.chunk_s", &stage->chunk_s,
                      "link groups of this many seconds of a fragment, so "
                      "its passes are linked to each other (0: whole "
                      "fragments)");
}

void AddDualBundleAdjusterOptions(OptionManager* m,
                                  DualBundleAdjusterStageOptions* stage) {
  DualBundleAdjusterOptions* o = &stage->adjuster;
  const std::string s = "DualBundleAdjuster.";
  m->AddDefaultOption(s + "huber_delta_px", &o->huber_delta_px);
  m->AddDefaultOption(s + "pose_sigma_m", &o->pose_sigma_m,
                      "of the trajectory-implied documentation pose");
  m->AddDefaultOption(s + "pose_sigma_deg", &o->pose_sigma_deg);
  m->AddDefaultOption(s + "refine_time_offset", &o->refine_time_offset);
  m->AddDefaultOption(s + "refine_image_times", &o->refine_image_times,
                      "per-image corrections on top of the offset");
  m->AddDefaultOption(s + "image_time_sigma_s", &o->image_time_sigma_s);
  m->AddDefaultOption(s + "refine_extrinsics", &o->refine_extrinsics,
                      "T_dl = cam0_from_cam2");
  m->AddDefaultOption(s + "refine_focal_length", &o->refine_focal_length);
  m->AddDefaultOption(s + "refine_principal_point", &o->refine_principal_point);
  m->AddDefaultOption(s + "refine_extra_params", &o->refine_extra_params);
  m->AddDefaultOption(s + "max_reprojection_error_px",
                      &o->max_reprojection_error_px, "outlier filter");
  m->AddDefaultOption(s + "num_outlier_rounds", &o->num_outlier_rounds);
  m->AddDefaultOption(s + "refine_trajectory", &o->refine_trajectory,
                      "also correct the localization trajectory (beyond "
                      "the paper)");
  m->AddDefaultOption(s + "trajectory_control_interval_s",
                      &o->trajectory_control_interval_s);
  m->AddDefaultOption(s + "trajectory_drift_m_per_m",
                      &o->trajectory_drift_m_per_m);
  m->AddDefaultOption(s + "trajectory_drift_deg_per_m",
                      &o->trajectory_drift_deg_per_m);
  m->AddDefaultOption(s + "max_num_iterations", &o->max_num_iterations);
  m->AddDefaultOption(s + "num_threads", &o->num_threads);
  m->AddDefaultOption(s + "min_image_observations",
                      &stage->min_image_observations,
                      "an image of sparse/0 needs at least");
}

int RunFragmentAlignerCommand(int argc, char** argv) {
  std::string dataset_path, workspace_path;
  bool overwrite = false;
  FragmentAlignerOptions aligner;
  OptionManager options(
      "fragment_aligner",
      "Places every documentation fragment of WORKSPACE (documentation_mapper) "
      "in the localization world frame: Horn Sim3 on camera centres to the "
      "trajectory-predicted ones, then Horn on axis-augmented poses. Writes "
      "WORKSPACE/unified/aligned/ and reports/fragment_aligner.json.");
  options.AddRequiredOption("dataset_path", &dataset_path);
  options.AddRequiredOption("workspace_path", &workspace_path);
  options.AddDefaultOption("overwrite", &overwrite);
  AddFragmentAlignerOptions(&options, &aligner);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  aligner.Check();
  const Workspace workspace(workspace_path, overwrite);
  const Json report = RunFragmentAlignerStage(workspace, dataset_path, aligner);
  workspace.WriteReport("fragment_aligner", report, &options);
  std::cout << "aligned " << report.at("fragments").size()
            << " fragment(s) and placed "
            << report.at("num_untracked_placed").AsInt()
            << " untracked image(s) from the trajectory\n";
  return EXIT_SUCCESS;
}

int RunFragmentLinkerCommand(int argc, char** argv) {
  std::string dataset_path, workspace_path;
  bool overwrite = false;
  FragmentLinkerStageOptions linker;
  OptionManager options(
      "fragment_linker",
      "Finds the landmarks the aligned fragments of WORKSPACE share "
      "(projection, descriptor, pose validation) and merges them; registers "
      "untracked images. Writes WORKSPACE/unified/linked/, the cross-fragment "
      "matches and two-view geometries into the database, and "
      "reports/fragment_linker.json.");
  options.AddRequiredOption("dataset_path", &dataset_path);
  options.AddRequiredOption("workspace_path", &workspace_path);
  options.AddDefaultOption("overwrite", &overwrite);
  AddFragmentLinkerOptions(&options, &linker);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  linker.Check();
  const Workspace workspace(workspace_path, overwrite);
  const Json report = RunFragmentLinkerStage(workspace, dataset_path, linker);
  workspace.WriteReport("fragment_linker", report, &options);
  std::cout << "merged " << report.at("num_merges").AsInt()
            << " landmarks, added "
            << report.at("num_observations_added").AsInt()
            << " observations, linked " << report.at("num_pairs_linked").AsInt()
            << " fragment pair(s)\n";
  return EXIT_SUCCESS;
}

void PrintAdjustment(const Json& report) {
  std::cout << "registered " << report.at("num_registered").AsInt() << " of "
            << report.at("num_images").AsInt()
            << " documentation images in one model; clock offset "
            << report.at("time_offset_s").AsDouble() << " s (prior "
            << report.at("time_offset_prior_s").AsDouble() << " s)\n";
}

int RunDualBundleAdjusterCommand(int argc, char** argv) {
  std::string dataset_path, workspace_path;
  bool overwrite = false;
  DualBundleAdjusterStageOptions adjuster;
  OptionManager options(
      "dual_bundle_adjuster",
      "The unified optimization of WORKSPACE/unified/linked/: reprojection, "
      "the pose constraint to the localization trajectory at each image's "
      "continuous time, priors on the times and on the one extrinsic. "
      "Writes WORKSPACE/sparse/0/, documentation/trajectory.txt, "
      "documentation/image_times.csv and reports/dual_bundle_adjuster.json.");
  options.AddRequiredOption("dataset_path", &dataset_path);
  options.AddRequiredOption("workspace_path", &workspace_path);
  options.AddDefaultOption("overwrite", &overwrite);
  AddDualBundleAdjusterOptions(&options, &adjuster);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  adjuster.Check();
  const Workspace workspace(workspace_path, overwrite);
  const Json report =
      RunDualBundleAdjusterStage(workspace, dataset_path, adjuster);
  workspace.WriteReport("dual_bundle_adjuster", report, &options);
  PrintAdjustment(report);
  return EXIT_SUCCESS;
}

int RunDualMapperCommand(int argc, char** argv) {
  std::string dataset_path, workspace_path, time_offset_s;
  bool overwrite = false;
  DualMapperOptions mapper;
  mapper.localization.vocabulary_path = DefaultVocabularyPath();
  OptionManager options(
      "dual_mapper",
      "The whole DC-SLAM pipeline from DATASET into WORKSPACE: "
      "localization_mapper, documentation_mapper (its mapping and extraction "
      "options as DocMapping.* and DocExtraction.*), fragment_aligner, then "
      "rounds of fragment_linker and dual_bundle_adjuster. The unified model "
      "is WORKSPACE/sparse/0/; reports/dual_mapper.json sums up.");
  options.AddRequiredOption("dataset_path", &dataset_path);
  options.AddRequiredOption("workspace_path", &workspace_path);
  options.AddDefaultOption("vocabulary_path",
                           &mapper.localization.vocabulary_path);
  options.AddDefaultOption("overwrite", &overwrite);
  options.AddDefaultOption("DualMapper.num_rounds", &mapper.num_rounds,
                           "link-and-adjust rounds");
  options.AddDefaultOption("DualMapper.reuse_localization",
                           &mapper.reuse_localization,
                           "keep the workspace's localization_mapper result "
                           "if there is one");
  options.AddDefaultOption("DualMapper.relink_search_radius_px",
                           &mapper.relink_search_radius_px,
                           "linker search radius after the first round");
  AddLocalizationOptions(&options, &mapper.localization);
  AddTimeOffsetOption(&options, &time_offset_s);
  AddDocumentationOptions(&options, &mapper.documentation, "DocMapping",
                          "DocExtraction");
  AddFragmentAlignerOptions(&options, &mapper.aligner);
  AddFragmentLinkerOptions(&options, &mapper.linker);
  AddDualBundleAdjusterOptions(&options, &mapper.adjuster);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  mapper.documentation.vocabulary_path = mapper.localization.vocabulary_path;
  mapper.documentation.time_offset_s = ParseTimeOffsetSeconds(time_offset_s);
  mapper.Check();
  const Workspace workspace(workspace_path, overwrite);
  const Json report = RunDualMapper(workspace, dataset_path, mapper);
  workspace.WriteReport("dual_mapper", report, &options);
  PrintAdjustment(report);
  return EXIT_SUCCESS;
}

}  // namespace dcslam
