#include "slam_frontend/documentation/documentation_stage.h"

#include <cmath>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/localization/localization_output.h"
#include "slam_frontend/localization/vocabulary_training.h"

namespace dcslam {
namespace {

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

DocumentationMapperOptions
DocumentationStageOptions::DefaultStageMapperOptions() {
  DocumentationMapperOptions mapper = DefaultDocumentationMapperOptions();
  mapper.features.extractor.max_num_features = 2000;
  return mapper;
}

void DocumentationStageOptions::Check() const {
  mapper.Check();
  output.Check();
  DCSLAM_CHECK(!time_offset_s || (std::isfinite(*time_offset_s) &&
                                  std::abs(*time_offset_s) < 3600),
               "--Documentation.time_offset_s must be below an hour");
}

std::optional<double> ParseTimeOffsetSeconds(const std::string& text) {
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  DCSLAM_CHECK(ParseDouble(text, &value) && std::isfinite(value) &&
                   std::abs(value) < 3600,
               "--Documentation.time_offset_s must be a number of seconds, "
               "got '"
                   << text << "'");
  return value;
}

Json RunDocumentationStage(const Workspace& workspace,
                           const std::string& dataset_path,
                           const DocumentationStageOptions& options) {
  options.Check();
  const std::string vocabulary_path = options.vocabulary_path.empty()
                                          ? DefaultVocabularyPath()
                                          : options.vocabulary_path;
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
  if (options.time_offset_s) {
    offset_s = *options.time_offset_s;
  } else if (!sensor.time_offset_prior_s) {
    warnings.push_back(dataset.cam2->name +
                       "/sensor.yaml has no time_offset_prior_s; using 0");
  }
  const int64_t offset_ns = static_cast<int64_t>(std::llround(offset_s * 1e9));
  DCSLAM_LOG(INFO) << "loading vocabulary " << vocabulary_path;
  const Vocabulary vocabulary = Vocabulary::Load(vocabulary_path);

  DocumentationRun run = RunDocumentationMapper(
      DocumentationImages(dataset), sensor.ToColmapCamera(1), trajectory,
      sensor.body_from_sensor, offset_ns, vocabulary, options.mapper);
  run.warnings.insert(run.warnings.begin(), warnings.begin(), warnings.end());
  for (size_t i = 0; i < run.warnings.size() && i < 20; ++i) {
    DCSLAM_LOG(WARNING) << run.warnings[i];
  }
  Json report =
      WriteDocumentationOutputs(workspace, dataset, run, options.output);
  report["mode"] =
      options.mapper.tracking.trajectory_guided ? "trajectory_guided" : "paper";
  report["vocabulary_path"] = vocabulary_path;
  report["time_offset_s"] = offset_s;
  Json warnings_json = Json::Array();
  for (const std::string& w : run.warnings) warnings_json.push_back(w);
  report["warnings"] = warnings_json;
  return report;
}

}  // namespace dcslam
