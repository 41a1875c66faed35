// documentation_mapper: monocular SLAM of the documentation camera guided
// by the localization trajectory already in the workspace.
#include <cstdlib>
#include <iostream>

#include "colmap_ext/util/option_manager.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/documentation/documentation_stage.h"
#include "slam_frontend/exe/commands.h"
#include "slam_frontend/localization/vocabulary_training.h"

namespace dcslam {

void AddDocumentationOptions(OptionManager* m, DocumentationStageOptions* stage,
                             const std::string& mapping_section,
                             const std::string& extraction_section) {
  DocumentationMapperOptions* o = &stage->mapper;
  m->AddDefaultOption("Documentation.proxy_long_side_px",
                      &o->features.proxy_long_side_px,
                      "features on a copy downscaled by a power of two "
                      "towards this long side");
  m->AddDefaultOption("Documentation.num_features",
                      &o->features.extractor.max_num_features);
  m->AddDefaultOption("Documentation.fragment_bundle_adjustment",
                      &o->fragment_bundle_adjustment);
  m->AddDefaultOption("Documentation.rescale_fragments", &o->rescale_fragments,
                      "scale each fragment by the trajectory's distance");
  m->AddDefaultOption("Documentation.min_inlier_fraction",
                      &o->min_inlier_fraction,
                      "of num_features: local-map inliers a tracked image "
                      "needs at least");
  m->AddDefaultOption("Documentation.early_rescale_distance_m",
                      &o->early_rescale_distance_m, "0 disables");
  AddExtractionOptions(m, &o->features.extractor, extraction_section);
  DocTrackerOptions& t = o->tracking;
  m->AddDefaultOption("DocTracking.trajectory_guided", &t.trajectory_guided,
                      "0: the paper's behaviour (constant velocity, a "
                      "fragment ends at the first failure)");
  m->AddDefaultOption("DocTracking.max_failed_frames", &t.max_failed_frames,
                      "consecutive failures that end a fragment");
  m->AddDefaultOption("DocTracking.max_pending_frames", &t.max_pending_frames,
                      "failed images kept for a retry (guided mode)");
  m->AddDefaultOption("DocTracking.min_init_parallax_deg",
                      &t.min_init_parallax_deg);
  m->AddDefaultOption("DocTracking.min_init_matches", &t.min_init_matches);
  m->AddDefaultOption("DocTracking.init_window_fraction",
                      &t.init_window_fraction, "paper mode");
  m->AddDefaultOption("DocTracking.search_radius_px", &t.search_radius_px,
                      "0 = by image size");
  m->AddDefaultOption("DocTracking.min_local_map_inliers",
                      &t.min_local_map_inliers);
  m->AddDefaultOption("DocTracking.max_local_keyframes",
                      &t.max_local_keyframes);
  LocalMapperOptions& mapping = o->mapping;
  m->AddDefaultOption(mapping_section + ".num_triangulation_neighbors",
                      &mapping.num_triangulation_neighbors);
  m->AddDefaultOption(mapping_section + ".local_bundle_adjustment",
                      &mapping.local_bundle_adjustment);
  m->AddDefaultOption("Output.min_pair_landmarks",
                      &stage->output.min_pair_landmarks,
                      "shared landmarks for a database image pair");
  m->AddDefaultOption("Output.sample_colors", &stage->output.sample_colors);
}

int RunDocumentationMapperCommand(int argc, char** argv) {
  std::string dataset_path, workspace_path;
  bool overwrite = false;
  DocumentationStageOptions stage;
  stage.vocabulary_path = DefaultVocabularyPath();
  std::string time_offset_s;
  OptionManager options(
      "documentation_mapper",
      "Monocular SLAM of the documentation camera (cam2 of DATASET) guided by "
      "the localization trajectory in WORKSPACE (run localization_mapper "
      "first): writes the images, features, matches and two-view geometries "
      "into the database, one COLMAP model per fragment in "
      "WORKSPACE/fragments/<k>/ and reports/documentation_mapper.json.");
  options.AddRequiredOption("dataset_path", &dataset_path);
  options.AddRequiredOption("workspace_path", &workspace_path);
  options.AddDefaultOption("vocabulary_path", &stage.vocabulary_path);
  options.AddDefaultOption("overwrite", &overwrite);
  AddTimeOffsetOption(&options, &time_offset_s);
  AddDocumentationOptions(&options, &stage, "Mapping", "Extraction");
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  stage.time_offset_s = ParseTimeOffsetSeconds(time_offset_s);
  stage.Check();
  const Workspace workspace(workspace_path, overwrite);
  const Json report = RunDocumentationStage(workspace, dataset_path, stage);
  workspace.WriteReport("documentation_mapper", report, &options);
  PrintDocumentationSummary(report);
  return EXIT_SUCCESS;
}

void AddTimeOffsetOption(OptionManager* options, std::string* time_offset_s) {
  options->AddDefaultOption(
      "Documentation.time_offset_s", time_offset_s,
      "clock offset (documentation time + offset = localization time); "
      "empty: time_offset_prior_s of cam2/sensor.yaml");
}

void PrintDocumentationSummary(const Json& report) {
  std::cout << "tracked " << report.at("num_tracked").AsInt() << " of "
            << report.at("num_images").AsInt() << " documentation images in "
            << report.at("num_fragments").AsInt() << " fragment(s), "
            << report.at("time_per_image_s").AsDouble() << " s per image\n";
}

}  // namespace dcslam
