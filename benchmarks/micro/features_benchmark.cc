// ORB extraction on rendered 1280x720 localization and documentation
// frames, and stereo matching of a rendered rectified pair, with the
// options the pipeline stages use at that size.
#include <benchmark/benchmark.h>

#include <exception>
#include <string>

#include "benchmarks/micro/micro_inputs.h"
#include "slam_frontend/documentation/documentation_stage.h"
#include "slam_frontend/features/orb_extractor.h"
#include "slam_frontend/features/stereo_matcher.h"
#include "slam_frontend/localization/localization_mapper.h"

namespace dcslam {
namespace {

// What the localization stage resolves for this camera (2000 features at
// 1280x720).
LocalizationMapperOptions LocalizationOptions(const SurveyRig& rig) {
  LocalizationMapperOptions options;
  ResolveForCamera(rig.options.loc_width, rig.options.loc_height,
                   rig.options.loc_rate_hz, &options);
  return options;
}

void SetRate(benchmark::State& state, const char* name, double per_iteration) {
  state.counters[name] = per_iteration;
  state.counters[std::string(name) + "/s"] = benchmark::Counter(
      per_iteration, benchmark::Counter::kIsIterationInvariantRate);
}

void ExtractOrb(benchmark::State& state, const cv::Mat& gray,
                const OrbExtractorOptions& options) {
  const OrbExtractor extractor(options);
  size_t keypoints = 0;
  for (auto _ : state) {
    const OrbFeatures features = extractor.Extract(gray);
    keypoints = features.keypoints.size();
    benchmark::DoNotOptimize(features.descriptors.data());
  }
  // A blank or broken render would make the timing meaningless.
  if (keypoints < 0.8 * options.max_num_features) {
    state.SkipWithError(("only " + std::to_string(keypoints) + " of " +
                         std::to_string(options.max_num_features) +
                         " ORB keypoints: unrealistic input image")
                            .c_str());
    return;
  }
  SetRate(state, "keypoints", static_cast<double>(keypoints));
}

void BM_OrbExtractLocalization(benchmark::State& state, MicroInputs* inputs) {
  try {
    const OrbExtractorOptions options =
        LocalizationOptions(inputs->rig()).extractor;
    ExtractOrb(state, inputs->Stereo().left.front(), options);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

void BM_OrbExtractDocumentation(benchmark::State& state, MicroInputs* inputs) {
  try {
    const OrbExtractorOptions options =
        DocumentationStageOptions::DefaultStageMapperOptions()
            .features.extractor;
    ExtractOrb(state, inputs->DocumentationImage(), options);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

void BM_StereoMatch(benchmark::State& state, MicroInputs* inputs) {
  try {
    const StereoSequence& stereo = inputs->Stereo();
    const LocalizationMapperOptions options =
        LocalizationOptions(inputs->rig());
    const OrbExtractor extractor(options.extractor);
    const OrbFeatures left = extractor.Extract(stereo.left.front());
    const OrbFeatures right = extractor.Extract(stereo.right.front());
    const Camera& camera = inputs->rig().loc_camera;
    const double baseline_m = inputs->rig().options.baseline_m;
    int matches = 0;
    for (auto _ : state) {
      const StereoMatches m = MatchStereo(left, right, camera.FocalLengthX(),
                                          baseline_m, options.stereo);
      matches = m.num_matches;
      benchmark::DoNotOptimize(m.u_right.data());
    }
    // The rendered pair matches about half the left keypoints (see
    // stereo_matcher_test); far fewer means the pair is broken.
    if (matches < 0.25 * left.keypoints.size()) {
      state.SkipWithError(("only " + std::to_string(matches) + " of " +
                           std::to_string(left.keypoints.size()) +
                           " keypoints matched in stereo")
                              .c_str());
      return;
    }
    state.counters["left_keypoints"] =
        static_cast<double>(left.keypoints.size());
    SetRate(state, "matches", matches);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

}  // namespace

void RegisterFeatureBenchmarks(MicroInputs* inputs) {
  benchmark::RegisterBenchmark("BM_OrbExtract/localization_1280x720",
                               BM_OrbExtractLocalization, inputs)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_OrbExtract/documentation_1280x720",
                               BM_OrbExtractDocumentation, inputs)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_StereoMatch/rectified_1280x720",
                               BM_StereoMatch, inputs)
      ->Unit(benchmark::kMillisecond);
}

}  // namespace dcslam
