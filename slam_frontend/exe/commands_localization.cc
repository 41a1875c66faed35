// Localization commands: localization_mapper and vocabulary_builder.
#include <iostream>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/option_manager.h"
#include "exporters/workspace/workspace.h"
#include "importers/dataset/dataset_files.h"
#include "slam_frontend/exe/commands.h"
#include "slam_frontend/localization/localization_stage.h"
#include "slam_frontend/localization/vocabulary_training.h"

namespace dcslam {

void AddLocalizationOptions(OptionManager* options,
                            LocalizationStageOptions* stage) {
  options->AddDefaultOption("Localization.max_stereo_time_difference_ms",
                            &stage->max_stereo_time_difference_ms);
  LocalizationMapperOptions* o = &stage->mapper;
  options->AddDefaultOption("Localization.num_features", &o->num_features,
                            "0 = by image size (1000 at 640x360 .. 2000)");
  options->AddDefaultOption("Localization.motion_model_radius_px",
                            &o->motion_model_radius_px, "0 = by image width");
  options->AddDefaultOption("Localization.keyframe_interval_s",
                            &o->keyframe_interval_s);
  options->AddDefaultOption("Localization.registration_gap_s",
                            &o->registration_gap_s,
                            "a sub-map started within this time after a loss "
                            "is registered with its parent");
  options->AddDefaultOption("Localization.close_depth_baselines",
                            &o->close_depth_baselines);
  options->AddDefaultOption("Localization.deterministic", &o->deterministic,
                            "single thread, identical results run to run");
  AddExtractionOptions(options, &o->extractor, "Extraction");
  StereoMatcherOptions& s = o->stereo;
  options->AddDefaultOption("Stereo.max_descriptor_distance",
                            &s.max_descriptor_distance);
  options->AddDefaultOption("Stereo.outlier_median_factor",
                            &s.outlier_median_factor);
  TrackerOptions& t = o->tracking;
  options->AddDefaultOption("Tracking.min_motion_model_matches",
                            &t.min_motion_model_matches);
  options->AddDefaultOption("Tracking.min_reference_matches",
                            &t.min_reference_matches);
  options->AddDefaultOption("Tracking.min_local_map_inliers",
                            &t.min_local_map_inliers);
  options->AddDefaultOption("Tracking.max_local_keyframes",
                            &t.max_local_keyframes);
  options->AddDefaultOption("Tracking.min_initialization_points",
                            &t.min_initialization_points);
  options->AddDefaultOption("Tracking.min_close_points", &t.min_close_points);
  LocalMapperOptions& m = o->mapping;
  options->AddDefaultOption("Mapping.num_triangulation_neighbors",
                            &m.num_triangulation_neighbors);
  options->AddDefaultOption("Mapping.local_bundle_adjustment",
                            &m.local_bundle_adjustment);
  options->AddDefaultOption("Mapping.cull_keyframes", &m.cull_keyframes);
  options->AddDefaultOption("Mapping.redundant_fraction",
                            &m.redundant_fraction);
}

void PrintLocalizationSummary(const Json& report) {
  std::cout << "tracked " << report.at("num_tracked").AsInt() << " of "
            << report.at("num_frames").AsInt() << " frames, "
            << report.at("num_keyframes").AsInt() << " keyframes, "
            << report.at("num_submaps").AsInt()
            << " sub-maps, real-time factor "
            << report.at("real_time_factor").AsDouble() << "\n";
}

void AddExtractionOptions(OptionManager* options, OrbExtractorOptions* orb,
                          const std::string& section) {
  options->AddDefaultOption(section + ".scale_factor", &orb->scale_factor);
  options->AddDefaultOption(section + ".num_levels", &orb->num_levels);
  options->AddDefaultOption(section + ".initial_fast_threshold",
                            &orb->initial_fast_threshold);
  options->AddDefaultOption(section + ".min_fast_threshold",
                            &orb->min_fast_threshold);
  options->AddDefaultOption(section + ".cell_size_px", &orb->cell_size_px);
}

int RunLocalizationMapperCommand(int argc, char** argv) {
  std::string dataset_path, workspace_path;
  bool overwrite = false;
  LocalizationStageOptions stage;
  stage.vocabulary_path = DefaultVocabularyPath();
  OptionManager options(
      "localization_mapper",
      "Stereo SLAM on the localization camera (cam0/cam1 of DATASET): writes "
      "WORKSPACE/localization/trajectory.txt, the keyframe model "
      "localization/sparse/, the database entries and "
      "reports/localization_mapper.json.");
  options.AddRequiredOption("dataset_path", &dataset_path);
  options.AddRequiredOption("workspace_path", &workspace_path);
  options.AddDefaultOption("vocabulary_path", &stage.vocabulary_path);
  options.AddDefaultOption("overwrite", &overwrite);
  AddLocalizationOptions(&options, &stage);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  stage.Check();
  const Workspace workspace(workspace_path, overwrite);
  const Json report = RunLocalizationStage(workspace, dataset_path, stage);
  workspace.WriteReport("localization_mapper", report, &options);
  PrintLocalizationSummary(report);
  return EXIT_SUCCESS;
}

int RunVocabularyBuilder(int argc, char** argv) {
  std::string image_path, output_path;
  bool overwrite = false;
  VocabularyTrainingOptions training;
  training.vocabulary.show_progress = true;
  int64_t seed = 0;
  OptionManager options(
      "vocabulary_builder",
      "Trains a bag-of-words vocabulary of ORB features (hierarchical "
      "k-medians) from the images under --image_path, for loop closing.");
  options.AddRequiredOption("image_path", &image_path,
                            "folder, searched recursively");
  options.AddRequiredOption("output_path", &output_path);
  options.AddDefaultOption("overwrite", &overwrite);
  options.AddDefaultOption("Vocabulary.max_num_images",
                           &training.max_num_images);
  options.AddDefaultOption("Vocabulary.branching_factor",
                           &training.vocabulary.branching_factor);
  options.AddDefaultOption("Vocabulary.depth", &training.vocabulary.depth);
  options.AddDefaultOption("Vocabulary.max_kmedians_iterations",
                           &training.vocabulary.max_kmedians_iterations);
  options.AddDefaultOption("Vocabulary.random_seed", &seed);
  options.AddDefaultOption("Vocabulary.num_threads", &training.num_threads);
  options.AddDefaultOption("Extraction.num_features",
                           &training.extractor.max_num_features);
  AddExtractionOptions(&options, &training.extractor, "Extraction");
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  DCSLAM_CHECK(seed >= 0, "--Vocabulary.random_seed must be >= 0");
  training.vocabulary.random_seed = static_cast<uint64_t>(seed);
  training.vocabulary.num_threads = training.num_threads;
  DCSLAM_CHECK(overwrite || !ExistsFile(output_path),
               output_path << " exists; pass --overwrite 1 to replace it");
  Json report = Json::Object();
  const Vocabulary vocabulary =
      TrainVocabularyFromImages(FindImageFiles(image_path), training, &report);
  vocabulary.Save(output_path);
  report["output_path"] = output_path;
  std::cout << report.Dump();
  WriteFileAtomic(output_path + ".json", report.Dump());
  return EXIT_SUCCESS;
}

}  // namespace dcslam
