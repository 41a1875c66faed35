// documentation_mapper: monocular SLAM of the documentation camera guided
// by the localization trajectory already in the workspace.
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/option_manager.h"
#include "exporters/workspace/workspace.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/documentation/documentation_mapper.h"
#include "slam_frontend/documentation/documentation_output.h"
#include "slam_frontend/exe/commands.h"
#include "slam_frontend/localization/localization_output.h"
#include "slam_frontend/localization/vocabulary_training.h"

namespace dcslam {
namespace {

void AddDocumentationOptions(OptionManager* m, DocumentationMapperOptions* o) {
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
  AddExtractionOptions(m, &o->features.extractor);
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
  m->AddDefaultOption("Mapping.num_triangulation_neighbors",
                      &mapping.num_triangulation_neighbors);
  m->AddDefaultOption("Mapping.local_bundle_adjustment",
                      &mapping.local_bundle_adjustment);
}

std::vector<DocImageInput> DocumentationImages(const Dataset& dataset) {
  std::vector<DocImageInput> images;
  for (size_t i = 0; i < dataset.cam2->images.size(); ++i) {
    DocImageInput image;
    image.timestamp_ns = dataset.cam2->images[i].timestamp_ns;
    image.name = dataset.cam2->ImageName(i);
    image.path = dataset.AbsolutePath(image.name);
    images.push_back(std::move(image));
  }
  return images;
}

}  // namespace

int RunDocumentationMapperCommand(int argc, char** argv) {
  std::string dataset_path, workspace_path;
  std::string vocabulary_path = DefaultVocabularyPath();
  bool overwrite = false;
  DocumentationMapperOptions mapper = DefaultDocumentationMapperOptions();
  mapper.features.extractor.max_num_features = 2000;
  DocumentationOutputOptions output;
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
  options.AddDefaultOption("vocabulary_path", &vocabulary_path);
  options.AddDefaultOption("overwrite", &overwrite);
  options.AddDefaultOption(
      "Documentation.time_offset_s", &time_offset_s,
      "clock offset (documentation time + offset = localization time); "
      "empty: time_offset_prior_s of cam2/sensor.yaml");
  AddDocumentationOptions(&options, &mapper);
  options.AddDefaultOption("Output.min_pair_landmarks",
                           &output.min_pair_landmarks,
                           "shared landmarks for a database image pair");
  options.AddDefaultOption("Output.sample_colors", &output.sample_colors);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  mapper.Check();
  output.Check();

  const Workspace workspace(workspace_path, overwrite);
  workspace.CheckOutsideDataset(dataset_path);
  DCSLAM_CHECK(ExistsFile(workspace.DatabasePath()),
               workspace.DatabasePath()
                   << " does not exist: run dcslam localization_mapper on "
                      "this workspace first");
  workspace.ClaimOutputs("documentation_mapper", DocumentationOutputs());
  DatasetOptions dataset_options;
  dataset_options.require_documentation = true;
  const Dataset dataset = LoadDataset(dataset_path, dataset_options);
  const Trajectory trajectory =
      ReadLocalizationTrajectory(workspace.DatabasePath());
  const SensorConfig& sensor = dataset.cam2->sensor;
  std::vector<std::string> warnings = dataset.warnings;
  double offset_s = sensor.time_offset_prior_s.value_or(0.0);
  if (!time_offset_s.empty()) {
    char* end = nullptr;
    offset_s = std::strtod(time_offset_s.c_str(), &end);
    DCSLAM_CHECK(end != time_offset_s.c_str() && *end == '\0' &&
                     std::isfinite(offset_s) && std::abs(offset_s) < 3600,
                 "--Documentation.time_offset_s must be a number of seconds, "
                 "got '"
                     << time_offset_s << "'");
  } else if (!sensor.time_offset_prior_s) {
    warnings.push_back(dataset.cam2->name +
                       "/sensor.yaml has no time_offset_prior_s; using 0");
  }
  const int64_t offset_ns = static_cast<int64_t>(std::llround(offset_s * 1e9));
  DCSLAM_LOG(INFO) << "loading vocabulary " << vocabulary_path;
  const Vocabulary vocabulary = Vocabulary::Load(vocabulary_path);

  DocumentationRun run = RunDocumentationMapper(
      DocumentationImages(dataset), sensor.ToColmapCamera(1), trajectory,
      sensor.body_from_sensor, offset_ns, vocabulary, mapper);
  run.warnings.insert(run.warnings.begin(), warnings.begin(), warnings.end());
  for (size_t i = 0; i < run.warnings.size() && i < 20; ++i) {
    DCSLAM_LOG(WARNING) << run.warnings[i];
  }
  Json report = WriteDocumentationOutputs(workspace, dataset, run, output);
  report["mode"] =
      mapper.tracking.trajectory_guided ? "trajectory_guided" : "paper";
  report["vocabulary_path"] = vocabulary_path;
  report["time_offset_s"] = offset_s;
  Json warnings_json = Json::Array();
  for (const std::string& w : run.warnings) warnings_json.push_back(w);
  report["warnings"] = warnings_json;
  workspace.WriteReport("documentation_mapper", report, &options);
  std::cout << "tracked " << report["num_tracked"].AsInt() << " of "
            << report["num_images"].AsInt() << " documentation images in "
            << report["num_fragments"].AsInt() << " fragment(s), "
            << report["time_per_image_s"].AsDouble() << " s per image\n";
  return EXIT_SUCCESS;
}

}  // namespace dcslam
