#include "slam_frontend/localization/localization_stage.h"

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/logging.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/localization/localization_input.h"
#include "slam_frontend/localization/localization_output.h"
#include "slam_frontend/localization/vocabulary_training.h"

namespace dcslam {

void LocalizationStageOptions::Check() const {
  mapper.Check();
  DCSLAM_CHECK(max_stereo_time_difference_ms >= 0,
               "--Localization.max_stereo_time_difference_ms must be >= 0");
}

Json RunLocalizationStage(const Workspace& workspace,
                          const std::string& dataset_path,
                          LocalizationStageOptions options) {
  options.Check();
  if (options.vocabulary_path.empty()) {
    options.vocabulary_path = DefaultVocabularyPath();
  }
  workspace.CheckOutsideDataset(dataset_path);
  workspace.ClaimOutputs("localization_mapper", LocalizationOutputs());
  DatasetOptions dataset_options;
  dataset_options.require_stereo = true;
  const Dataset dataset = LoadDataset(dataset_path, dataset_options);
  std::vector<std::string> warnings = dataset.warnings;
  const std::vector<StereoImagePair> pairs = PairStereoImages(
      dataset,
      static_cast<int64_t>(options.max_stereo_time_difference_ms * 1e6),
      &warnings);
  LocalizationMapperOptions& mapper = options.mapper;
  const Camera left = dataset.cam0->sensor.ToColmapCamera(1);
  ResolveForCamera(static_cast<int>(left.width), static_cast<int>(left.height),
                   LocalizationFrameRate(dataset), &mapper);
  const auto camera =
      MakeSlamCamera(left, LeftFromRight(dataset), mapper.extractor,
                     mapper.close_depth_baselines);
  DCSLAM_LOG(INFO) << "loading vocabulary " << options.vocabulary_path;
  const Vocabulary vocabulary = Vocabulary::Load(options.vocabulary_path);

  LocalizationRun run =
      RunLocalizationMapper(pairs, camera, vocabulary, mapper);
  run.warnings.insert(run.warnings.begin(), warnings.begin(), warnings.end());
  for (size_t i = 0; i < run.warnings.size() && i < 20; ++i) {
    DCSLAM_LOG(WARNING) << run.warnings[i];
  }
  Json report = WriteLocalizationOutputs(workspace, dataset, run);
  report["vocabulary"] = vocabulary.Summary();
  report["vocabulary_path"] = options.vocabulary_path;
  Json warnings_json = Json::Array();
  for (const std::string& w : run.warnings) warnings_json.push_back(w);
  report["warnings"] = warnings_json;
  return report;
}

}  // namespace dcslam
