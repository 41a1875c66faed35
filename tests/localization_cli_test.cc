// `dcslam localization_mapper` end to end on the tiny survey: outputs in
// the workspace, a report, refusal to replace outputs, and a keyframe model
// the colmap binary reads.
#include <gtest/gtest.h>

#include <cstdlib>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/testing.h"
#include "importers/dataset/dataset_files.h"
#include "slam_frontend/localization/localization_output.h"

namespace dcslam {
namespace {

std::string SurveyPath() {
  const char* path = std::getenv("DCSLAM_TINY_SURVEY");
  return path ? path : "";
}

TEST(LocalizationCli, WritesWorkspaceOutputs) {
  if (!ExistsDir(SurveyPath())) GTEST_SKIP() << "no DCSLAM_TINY_SURVEY";
  const std::string workspace = CreateTestDir() + "/ws";
  const std::string command = DcslamBinary() +
                              " localization_mapper --dataset_path " +
                              SurveyPath() + " --workspace_path " + workspace;
  std::string out;
  ASSERT_EQ(RunShell(command, &out), 0) << out;

  const Json report = Json::Parse(
      ReadTextFile(workspace + "/reports/localization_mapper.json"));
  for (const char* key :
       {"num_frames", "num_tracked", "num_keyframes", "num_landmarks",
        "num_submaps", "timings", "real_time_factor", "options_ini"}) {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  for (const char* stage : {"extraction", "stereo_matching", "tracking",
                            "local_mapping", "loop_closing"}) {
    EXPECT_TRUE(report.at("timings").contains(stage)) << stage;
  }
  const auto poses =
      ReadTumTrajectory(workspace + "/localization/trajectory.txt");
  EXPECT_EQ(static_cast<int64_t>(poses.size()),
            report.at("num_tracked").AsInt());

  // Keyframes are database images named relative to the dataset, and the
  // keyframe model references them.
  Database database(workspace + "/database.db", OpenMode::kReadOnly);
  const Reconstruction model = ReadModel(workspace + "/localization/sparse/0");
  EXPECT_EQ(static_cast<int64_t>(model.images.size()),
            report.at("num_keyframes").AsInt());
  EXPECT_GT(model.points3D.size(), 500u);
  for (const auto& [id, image] : model.images) {
    EXPECT_EQ(database.ReadImage(id).name, image.name);
    EXPECT_EQ(image.name.rfind("cam0/data/", 0), 0u) << image.name;
    EXPECT_EQ(database.ReadKeypoints(id).rows(),
              static_cast<int>(image.points2D.size()));
  }
  EXPECT_EQ(database.ReadTrajectory("localization").size(),
            static_cast<size_t>(report.at("num_frames").AsInt()));

  // The documentation stages read the trajectory back from the database.
  const Trajectory trajectory =
      ReadLocalizationTrajectory(workspace + "/database.db");
  EXPECT_EQ(static_cast<int64_t>(trajectory.size()),
            report.at("num_tracked").AsInt());
  Rigid3d mid;
  const int64_t t_mid = (poses[10].timestamp_ns + poses[11].timestamp_ns) / 2;
  ASSERT_TRUE(trajectory.Interpolate(t_mid, &mid));
  EXPECT_LT((mid.translation - 0.5 * (poses[10].world_from_cam.translation +
                                      poses[11].world_from_cam.translation))
                .norm(),
            1e-6);

  // A second run refuses to replace the outputs; with --overwrite it
  // replaces its keyframe images instead of adding to them.
  ASSERT_NE(RunShell(command, &out), 0);
  EXPECT_NE(out.find("--overwrite"), std::string::npos) << out;
  if (HasColmap()) {
    ASSERT_EQ(RunShell("colmap model_analyzer --path " + workspace +
                           "/localization/sparse/0",
                       &out),
              0)
        << out;
    EXPECT_NE(
        out.find("Registered images: " + std::to_string(model.images.size())),
        std::string::npos)
        << out;
  }

  ASSERT_EQ(RunShell(command + " --overwrite 1", &out), 0) << out;
  {
    const Json rerun = Json::Parse(
        ReadTextFile(workspace + "/reports/localization_mapper.json"));
    Database again(workspace + "/database.db", OpenMode::kReadOnly);
    size_t cam0_images = 0;
    for (const DatabaseImage& image : again.ReadAllImages()) {
      cam0_images += image.name.rfind("cam0/", 0) == 0;
      EXPECT_TRUE(again.ExistsKeypoints(image.image_id)) << image.name;
    }
    EXPECT_EQ(static_cast<int64_t>(cam0_images),
              rerun.at("num_keyframes").AsInt());
  }
}

TEST(LocalizationCli, BadDatasetIsAClearError) {
  std::string out;
  EXPECT_NE(RunShell(DcslamBinary() +
                         " localization_mapper --dataset_path /nonexistent/ds "
                         "--workspace_path " +
                         CreateTestDir() + "/ws",
                     &out),
            0);
  EXPECT_NE(out.find("/nonexistent/ds"), std::string::npos) << out;
}

}  // namespace
}  // namespace dcslam
