// Deterministic inputs of the micro-benchmarks, built in memory: images
// rendered by the survey simulator at the "small" preset (1280x720 stereo
// localization camera and 1280x720 documentation camera over a 6 x 6 m
// lawn), plus the registration entry points of each benchmark file.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "importers/simulator/renderer.h"
#include "importers/simulator/scene.h"
#include "importers/simulator/survey.h"
#include "importers/survey_path/survey_path.h"
#include "importers/survey_path/survey_rig.h"

namespace dcslam {

struct MicroInputsOptions {
  uint64_t seed = 7;
  // Time on the survey path of the first rendered frame: mid-way along the
  // first pass, so the cameras see ground, plants and tags.
  double start_time_s = 2.5;
  int num_stereo_frames = 3;  // Consecutive frames at the rig's rate.

  void Check() const;
};

// A rendered rectified stereo sequence (CV_8UC1, localization camera size).
struct StereoSequence {
  std::vector<int64_t> timestamps_ns;
  std::vector<cv::Mat> left;
  std::vector<cv::Mat> right;
};

// Builds each input on first use (scene ~2 s, one render ~0.3 s), so a
// filtered run only pays for what it needs. Not thread-safe: benchmarks are
// registered and run from one thread.
class MicroInputs {
 public:
  explicit MicroInputs(const MicroInputsOptions& options);  // Check()s.

  const SurveyOptions& survey() { return site().options; }
  const SurveyRig& rig() { return site().rig; }
  const StereoSequence& Stereo();
  // The documentation camera's colour frame, converted to grey as the
  // documentation stage reads it.
  const cv::Mat& DocumentationImage();

 private:
  struct SiteData {
    SurveyOptions options;
    std::unique_ptr<Scene> scene;
    std::unique_ptr<SurveyPath> path;
    SurveyRig rig;
  };
  SiteData& site();
  cv::Mat Render(const CameraRays& rays, const RenderOptions& render,
                 const Rigid3d& walker_from_cam, double t_s, uint64_t noise);

  MicroInputsOptions options_;
  std::unique_ptr<SiteData> site_;
  std::unique_ptr<StereoSequence> stereo_;
  cv::Mat documentation_;
};

// Each benchmark file registers its benchmarks; `inputs` outlives the run.
void RegisterFeatureBenchmarks(MicroInputs* inputs);
void RegisterTrackingBenchmarks(MicroInputs* inputs);
void RegisterOptimizationBenchmarks();

}  // namespace dcslam
