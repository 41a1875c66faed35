// The dcslam command line: help, option errors, INI projects, and the
// refusal to replace outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

int Dcslam(const std::string& args, std::string* output) {
  return RunShell(DcslamBinary() + " " + args, output);
}

TEST(Cli, HelpListsCommandsAndOptions) {
  std::string out;
  ASSERT_EQ(Dcslam("help", &out), 0);
  for (const char* command :
       {"database_creator", "dataset_validator", "model_analyzer",
        "model_converter", "simulate_survey", "synthetic_database"}) {
    EXPECT_NE(out.find(command), std::string::npos) << command;
  }
  ASSERT_EQ(Dcslam("synthetic_database -h", &out), 0);
  EXPECT_NE(out.find("--Synthetic.num_images"), std::string::npos);
  EXPECT_NE(out.find("--project_path"), std::string::npos);
}

TEST(Cli, ErrorsAreOneLineAndNonZero) {
  std::string out;
  EXPECT_NE(Dcslam("no_such_command", &out), 0);
  EXPECT_NE(out.find("unknown command"), std::string::npos);
  EXPECT_NE(Dcslam("synthetic_database --Synthetic.nmu_images 3", &out), 0);
  EXPECT_NE(out.find("Synthetic.nmu_images"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(Dcslam("model_analyzer --path /nonexistent/model", &out), 0);
  EXPECT_NE(out.find("/nonexistent/model"), std::string::npos) << out;
  EXPECT_NE(Dcslam("dataset_validator --dataset_path /nonexistent/ds", &out),
            0);
  EXPECT_NE(out.find("/nonexistent/ds"), std::string::npos) << out;
}

TEST(Cli, ProjectIniReproducesARun) {
  const std::string dir = CreateTestDir();
  std::string out;
  ASSERT_EQ(Dcslam("synthetic_database --workspace_path " + dir +
                       "/a --Synthetic.num_images 9 --Synthetic.seed 4",
                   &out),
            0)
      << out;
  const std::string ini = dir + "/a/reports/synthetic_database.ini";
  ASSERT_TRUE(ExistsFile(ini));
  EXPECT_NE(ReadTextFile(ini).find("num_images=9"), std::string::npos);
  // The INI's workspace_path is overridden on the command line.
  ASSERT_EQ(Dcslam("synthetic_database --project_path " + ini +
                       " --workspace_path " + dir + "/b",
                   &out),
            0)
      << out;
  const Json a =
      Json::Parse(ReadTextFile(dir + "/a/reports/synthetic_database.json"));
  const Json b =
      Json::Parse(ReadTextFile(dir + "/b/reports/synthetic_database.json"));
  EXPECT_EQ(a.at("num_images").AsInt(), 9);
  EXPECT_EQ(a.at("num_points3D").AsInt(), b.at("num_points3D").AsInt());
  EXPECT_EQ(a.at("num_verified_pairs").AsInt(),
            b.at("num_verified_pairs").AsInt());
}

TEST(Cli, OutputsAreNotReplacedWithoutOverwrite) {
  const std::string dir = CreateTestDir();
  std::string out;
  ASSERT_EQ(Dcslam("synthetic_database --workspace_path " + dir, &out), 0);
  const std::string before = ReadTextFile(dir + "/database.db");
  EXPECT_NE(Dcslam("synthetic_database --workspace_path " + dir +
                       " --Synthetic.seed 9",
                   &out),
            0);
  EXPECT_NE(out.find("--overwrite"), std::string::npos) << out;
  EXPECT_EQ(ReadTextFile(dir + "/database.db"), before);
  EXPECT_EQ(Dcslam("synthetic_database --workspace_path " + dir +
                       " --Synthetic.seed 9 --overwrite 1",
                   &out),
            0)
      << out;
  EXPECT_NE(ReadTextFile(dir + "/database.db"), before);
}

TEST(Cli, SimulateSurveyOptionsAndErrors) {
  const std::string dir = CreateTestDir();
  std::string out;
  ASSERT_EQ(Dcslam("simulate_survey -h --preset small --scene marsh", &out), 0);
  // The preset and scene set the defaults shown.
  EXPECT_NE(out.find("--Rig.loc_rate_hz"), std::string::npos) << out;
  EXPECT_NE(out.find("--Terrain.bump_m"), std::string::npos);
  EXPECT_NE(Dcslam("simulate_survey --output_path " + dir + "/s --preset huge",
                   &out),
            0);
  EXPECT_NE(out.find("tiny, small or paper"), std::string::npos) << out;
  EXPECT_NE(Dcslam("simulate_survey --output_path " + dir +
                       "/s --Tags.num_tags 4",
                   &out),
            0);
  EXPECT_NE(out.find("Tags.num_tags"), std::string::npos) << out;
  const std::string run = "simulate_survey --output_path " + dir +
                          "/s --max_duration_s 0.3 --Report.orb_stats_every 0";
  ASSERT_EQ(Dcslam(run, &out), 0) << out;
  const Json report = Json::Parse(ReadTextFile(dir + "/s/reports/simulate_survey.json"));
  EXPECT_GT(report.at("num_documentation_frames").AsInt(), 0);
  EXPECT_TRUE(ExistsFile(dir + "/s/reports/simulate_survey.ini"));
  const std::string truth = ReadTextFile(dir + "/s/groundtruth/truth.yaml");
  EXPECT_NE(Dcslam(run + " --seed 2", &out), 0);
  EXPECT_NE(out.find("--overwrite"), std::string::npos) << out;
  EXPECT_EQ(ReadTextFile(dir + "/s/groundtruth/truth.yaml"), truth);
  ASSERT_EQ(Dcslam(run + " --seed 2 --overwrite 1", &out), 0) << out;
  EXPECT_NE(ReadTextFile(dir + "/s/groundtruth/truth.yaml"), truth);
}

TEST(Cli, ModelConverterRoundTrip) {
  const std::string dir = CreateTestDir();
  std::string out;
  ASSERT_EQ(Dcslam("synthetic_database --workspace_path " + dir, &out), 0);
  const std::string model = dir + "/groundtruth/sparse";
  ASSERT_EQ(Dcslam("model_converter --input_path " + model + " --output_path " +
                       dir + "/txt --output_type TXT",
                   &out),
            0)
      << out;
  ASSERT_EQ(Dcslam("model_analyzer --path " + dir + "/txt --output_path " +
                       dir + "/stats.json",
                   &out),
            0)
      << out;
  const Json stats = Json::Parse(ReadTextFile(dir + "/stats.json"));
  EXPECT_EQ(stats.at("num_points3D").AsInt(),
            static_cast<int64_t>(ReadModel(model).points3D.size()));
  EXPECT_NE(Dcslam("model_converter --input_path " + model + " --output_path " +
                       dir + "/txt --output_type TXT",
                   &out),
            0);
  EXPECT_NE(Dcslam("model_converter --input_path " + model + " --output_path " +
                       dir + "/x --output_type PLYX",
                   &out),
            0);
}

TEST(Cli, TrajectoryEvaluatorAlignsAndReports) {
  const std::string dir = CreateTestDir();
  // A helix and the same helix moved rigidly by (1, 2, 3) with a 90 deg yaw.
  std::string reference, estimate;
  for (int i = 0; i < 50; ++i) {
    const double a = 0.2 * i;
    const double x = std::cos(a), y = std::sin(a), z = 0.05 * i;
    char line[256];
    std::snprintf(line, sizeof(line),
                  "%d.000000000 %.12f %.12f %.12f 0 0 0 1\n", i, x, y, z);
    reference += line;
    std::snprintf(line, sizeof(line),
                  "%d.000000000 %.12f %.12f %.12f 0 0 0.7071067811865476 "
                  "0.7071067811865476\n",
                  i, -y + 1, x + 2, z + 3);
    estimate += line;
  }
  WriteFileAtomic(dir + "/ref.txt", reference);
  WriteFileAtomic(dir + "/est.txt", estimate);
  std::string out;
  ASSERT_EQ(Dcslam("trajectory_evaluator --estimate_path " + dir +
                       "/est.txt --reference_path " + dir +
                       "/ref.txt --output_path " + dir + "/ate.json",
                   &out),
            0)
      << out;
  const Json ate = Json::Parse(ReadTextFile(dir + "/ate.json"));
  EXPECT_EQ(ate.at("num_associated").AsInt(), 50);
  EXPECT_LT(ate.at("ate_translation_m").at("rmse").AsDouble(), 1e-9);
  // Without alignment the offset shows.
  ASSERT_EQ(Dcslam("trajectory_evaluator --estimate_path " + dir +
                       "/est.txt --reference_path " + dir +
                       "/ref.txt --Evaluation.alignment NONE --output_path " +
                       dir + "/raw.json",
                   &out),
            0)
      << out;
  const Json raw = Json::Parse(ReadTextFile(dir + "/raw.json"));
  EXPECT_GT(raw.at("ate_translation_m").at("rmse").AsDouble(), 1.0);
  EXPECT_NE(Dcslam("trajectory_evaluator --estimate_path " + dir +
                       "/est.txt --reference_path " + dir +
                       "/ref.txt --Evaluation.alignment AFFINE",
                   &out),
            0);
}

}  // namespace
}  // namespace dcslam
