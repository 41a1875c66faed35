#include "importers/simulator/survey.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"
#include "importers/dataset/dataset.h"

namespace dcslam {
namespace {

namespace fs = std::filesystem;

SurveyOptions ShortSurvey(const std::string& path, int seed) {
  SurveyOptions o;
  o.output_path = path;
  o.seed = seed;
  o.max_duration_s = 0.8;  // A few frames of each camera.
  return o;
}

// Every file below `root` except the timing report, by relative path.
std::map<std::string, std::string> ReadTree(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), root).string();
    if (rel.rfind("reports/", 0) == 0) continue;
    files[rel] = ReadTextFile(e.path().string());
  }
  return files;
}

TEST(SimulateSurvey, SameSeedGivesIdenticalBytes) {
  const std::string dir = CreateTestDir();
  SimulateSurvey(ShortSurvey(JoinPaths(dir, "a"), 3));
  SurveyOptions b = ShortSurvey(JoinPaths(dir, "b"), 3);
  b.num_threads = 1;  // Thread count must not matter.
  SimulateSurvey(b);
  const auto files_a = ReadTree(JoinPaths(dir, "a"));
  const auto files_b = ReadTree(JoinPaths(dir, "b"));
  ASSERT_GT(files_a.size(), 20u);
  ASSERT_EQ(files_a.size(), files_b.size());
  for (const auto& [name, bytes] : files_a) {
    ASSERT_TRUE(files_b.count(name)) << name;
    EXPECT_TRUE(bytes == files_b.at(name)) << name << " differs";
  }
  SimulateSurvey(ShortSurvey(JoinPaths(dir, "c"), 4));
  const auto files_c = ReadTree(JoinPaths(dir, "c"));
  EXPECT_NE(files_a.at("groundtruth/truth.yaml"),
            files_c.at("groundtruth/truth.yaml"));
}

TEST(SimulateSurvey, WritesALoadableDatasetWithTruth) {
  const std::string dir = JoinPaths(CreateTestDir(), "survey");
  const Json report = SimulateSurvey(ShortSurvey(dir, 1));
  const Dataset dataset = LoadDataset(dir, DatasetOptions());
  ASSERT_TRUE(dataset.cam0 && dataset.cam1 && dataset.cam2);
  EXPECT_TRUE(dataset.warnings.empty());
  EXPECT_EQ(static_cast<int64_t>(dataset.cam0->images.size()),
            report.at("num_localization_frames").AsInt());
  EXPECT_EQ(static_cast<int64_t>(dataset.cam2->images.size()),
            report.at("num_documentation_frames").AsInt());
  ASSERT_EQ(dataset.groundtruth_cam2.size(), dataset.cam2->images.size());
  for (size_t i = 0; i < dataset.cam2->images.size(); ++i) {
    EXPECT_EQ(dataset.groundtruth_cam2[i].timestamp_ns,
              dataset.cam2->images[i].timestamp_ns);
  }
  EXPECT_EQ(dataset.gcps.size(), 9u);
  for (const char* f :
       {"groundtruth/cam0.txt", "groundtruth/cam1.txt", "groundtruth/cam2.txt",
        "groundtruth/truth.yaml", "groundtruth/cam2_times.csv", "gcp.csv",
        "groundtruth/sparse_cam2/images.txt", "reports/simulate_survey.json"}) {
    EXPECT_TRUE(ExistsFile(JoinPaths(dir, f))) << f;
  }
  EXPECT_GT(report.at("cameras")
                .at("documentation")
                .at("orb_keypoints")
                .at("mean")
                .AsDouble(),
            300.0);
}

TEST(SimulateSurvey, RefusesToReplaceASurveyWithoutOverwrite) {
  const std::string dir = JoinPaths(CreateTestDir(), "survey");
  SurveyOptions o = ShortSurvey(dir, 1);
  o.max_duration_s = 0.3;
  SimulateSurvey(o);
  WriteFileAtomic(JoinPaths(dir, "notes.txt"), "user data");
  try {
    SimulateSurvey(o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos)
        << e.what();
  }
  o.overwrite = true;
  SimulateSurvey(o);
  // Only the simulator's own outputs are replaced.
  EXPECT_EQ(ReadTextFile(JoinPaths(dir, "notes.txt")), "user data");
}

TEST(SimulateSurvey, LocalizationFailuresDarkenStereoFramesOnly) {
  const std::string dir = JoinPaths(CreateTestDir(), "survey");
  SurveyOptions o = ShortSurvey(dir, 2);
  o.max_duration_s = 0.0;  // The whole walk, at thumbnail resolution.
  o.rig.loc_width = 160;
  o.rig.loc_height = 90;
  o.rig.doc_width = 160;
  o.rig.doc_height = 90;
  o.orb_stats_every = 0;
  o.failures.num_failures = 2;
  o.failures.duration_s = 1.5;
  const Json report = SimulateSurvey(o);
  const Json& spans = report.at("failure_spans_s");
  ASSERT_EQ(spans.size(), 2u);
  const Dataset dataset = LoadDataset(dir, DatasetOptions());
  int dark = 0, bright = 0;
  for (size_t i = 0; i < dataset.cam0->images.size(); ++i) {
    const double t_s = (dataset.cam0->images[i].timestamp_ns - o.start_time_ns) * 1e-9;
    bool lost = false;
    for (size_t k = 0; k < spans.size(); ++k) {
      lost |= t_s >= spans[k][0].AsDouble() && t_s < spans[k][1].AsDouble();
    }
    const double mean = cv::mean(cv::imread(dataset.AbsolutePath(dataset.cam0->ImageName(i)),
                                            cv::IMREAD_GRAYSCALE))[0];
    if (lost) {
      EXPECT_LT(mean, 12.0) << i;
      ++dark;
    } else {
      EXPECT_GT(mean, 30.0) << i;
      ++bright;
    }
  }
  // 1.5 s at 15 fps per span; documentation frames are unaffected.
  EXPECT_NEAR(dark, 2 * 22, 3);
  EXPECT_GT(bright, 5 * dark);
  const std::string truth = ReadTextFile(JoinPaths(dir, "groundtruth/truth.yaml"));
  EXPECT_NE(truth.find("localization_failures_s: [["), std::string::npos);
}

TEST(SimulateSurvey, RejectsBadOptions) {
  SurveyOptions o = ShortSurvey(JoinPaths(CreateTestDir(), "x"), 1);
  o.scene.tags.num_tags = 4;
  EXPECT_THROW(SimulateSurvey(o), Error);
  EXPECT_THROW(ApplySurveyPreset("huge", "lawn", &o), Error);
  EXPECT_THROW(ApplySurveyPreset("tiny", "desert", &o), Error);
  o = ShortSurvey("", 1);
  EXPECT_THROW(SimulateSurvey(o), Error);
}

}  // namespace
}  // namespace dcslam
