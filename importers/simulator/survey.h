// `dcslam simulate_survey`: renders a dual-camera survey (stereo
// localization camera + downward documentation camera) of a simulated site
// into the dataset layout, with exact ground truth in groundtruth/.
#pragma once

#include <cstdint>
#include <string>

#include "colmap_ext/util/json.h"
#include "importers/simulator/renderer.h"
#include "importers/simulator/scene.h"
#include "importers/survey_path/survey_path.h"
#include "importers/survey_path/survey_rig.h"

namespace dcslam {

struct CameraFailureOptions {
  // Spans where a camera sees nothing useful, to exercise sub-maps and
  // fragments: "dark" (lens covered) or "occluded" (something right in
  // front), on the "localization" (stereo) camera, the "documentation"
  // camera or "both".
  int num_failures = 0;
  double duration_s = 1.0;
  std::string kind = "dark";
  std::string camera = "localization";
  bool Affects(int camera_index) const {
    return camera == "both" ||
           (camera == "documentation") == (camera_index == 2);
  }

  void Check() const;
};

struct SurveyOptions {
  std::string output_path;
  std::string preset = "tiny";  // tiny | small | paper
  int seed = 1;
  bool overwrite = false;
  int num_threads = 2;
  // Stops the survey early (seconds; <= 0: the whole path).
  double max_duration_s = 0.0;
  int64_t start_time_ns = 1700000000000000000;  // Localization clock.
  // Slow auto-exposure drift (relative amplitude) and its time scale.
  double exposure_variation = 0.06;
  double exposure_period_s = 5.0;
  std::string doc_image_format = "jpg";  // jpg | png
  int jpeg_quality = 95;
  // ORB keypoints are counted on every N-th image per camera (0: never).
  int orb_stats_every = 10;

  SceneOptions scene;
  SurveyPathOptions path;
  SurveyRigOptions rig;
  RenderOptions loc_render;
  RenderOptions doc_render;
  CameraFailureOptions failures;

  SurveyOptions();
  void Check() const;
};

// Sets everything a preset fixes (patch, rig, rates, resolutions) and the
// scene's defaults. Throws for an unknown preset or scene.
void ApplySurveyPreset(const std::string& preset, const std::string& scene,
                       SurveyOptions* options);

// Fills the options derived from others (the path's patch, texture and
// terrain extents) and checks everything.
SurveyOptions ResolveSurveyOptions(const SurveyOptions& options);

// Renders and writes the dataset; returns the report also written to
// OUTPUT/reports/simulate_survey.json.
Json SimulateSurvey(const SurveyOptions& options);

}  // namespace dcslam
