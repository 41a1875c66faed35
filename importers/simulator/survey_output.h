// Writing a simulated survey: the dataset folders, ground truth and report.
// Internal to the simulator.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "colmap_ext/util/json.h"
#include "importers/simulator/survey.h"

namespace dcslam {

// One rendered frame (a stereo pair counts as one job of two images).
struct FrameJob {
  int camera = 0;            // 0: stereo pair (cam0 + cam1), 2: documentation.
  int index = 0;             // Frame index within its camera.
  int64_t timestamp_ns = 0;  // Written to data.csv (the camera's clock).
  int64_t true_time_ns = 0;  // Localization clock.
};

struct FrameResult {
  double render_s = 0.0;
  int orb_keypoints = -1;  // -1: not counted.
  int64_t bytes = 0;
};

struct SurveyTruth {
  const Scene* scene = nullptr;
  const SurveyPath* path = nullptr;
  const SurveyRig* rig = nullptr;
  std::vector<int64_t> loc_times;
  std::vector<DocumentationFrameTime> doc_times;
  double duration_s = 0.0;
  std::string doc_ext;
  std::vector<std::pair<double, double>> failures;  // Path seconds.
};

class SurveyOutput {
 public:
  // Refuses a folder that already holds a survey unless `overwrite`, which
  // removes only what the simulator writes.
  SurveyOutput(std::string path, bool overwrite);

  // Thread-safe. Returns the bytes written.
  int64_t WriteImage(int camera, const std::string& filename,
                     const cv::Mat& image, int jpeg_quality) const;
  // data.csv, sensor.yaml, gcp.csv and groundtruth/ (written last, so an
  // interrupted run never looks like a complete dataset).
  void WriteTruth(const SurveyOptions& options, const SurveyTruth& truth) const;
  void WriteReport(const Json& report) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

Json FailureSpansJson(const std::vector<std::pair<double, double>>& spans);
Json CameraStatsJson(const std::vector<FrameJob>& jobs,
                     const std::vector<FrameResult>& results,
                     const SurveyRig& rig);

}  // namespace dcslam
