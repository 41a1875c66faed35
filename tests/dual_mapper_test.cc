// `dcslam dual_mapper` on the tiny survey (CTest fixture tiny_dual: the
// whole pipeline into DCSLAM_TINY_DUAL_WORKSPACE, started from a clock-offset
// prior 0.3 s off the truth): one model with every documentation image, the
// clock offset and the extrinsic recovered, metric geometry, and outputs
// COLMAP reads.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/testing.h"
#include "importers/dataset/dataset.h"
#include "tests/survey_test_util.h"

namespace dcslam {
namespace {

Eigen::Matrix4d EurocMatrix(const YAML::Node& node) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = node["data"][i].as<double>();
  return m;
}

Eigen::Matrix4d EurocMatrix(const Json& node) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = node.at("data")[i].AsDouble();
  return m;
}

class DualMapperTest : public ::testing::Test {
 protected:
  void SetUp() override {
    survey_ = Env("DCSLAM_TINY_SURVEY");
    workspace_ = Env("DCSLAM_TINY_DUAL_WORKSPACE");
    if (!ExistsFile(workspace_ + "/reports/dual_mapper.json")) {
      GTEST_SKIP() << "no dual-mapped tiny survey (fixture tiny_dual)";
    }
    DocumentationTruth truth = LoadDocumentationTruth(survey_);
    dataset_ = std::move(truth.dataset);
    time_of_ = std::move(truth.time_of);
    truth_ = std::move(truth.world_from_cam);
    truth_yaml_ = YAML::LoadFile(survey_ + "/groundtruth/truth.yaml");
    report_ =
        Json::Parse(ReadTextFile(workspace_ + "/reports/dual_mapper.json"));
  }

  std::string survey_, workspace_;
  Dataset dataset_;
  std::map<std::string, int64_t> time_of_;
  std::map<int64_t, Rigid3d> truth_;
  YAML::Node truth_yaml_;
  Json report_;
};

TEST_F(DualMapperTest, EveryDocumentationImageIsInOneModel) {
  const int64_t num_images = dataset_.cam2->images.size();
  EXPECT_EQ(report_.at("num_images").AsInt(), num_images);
  EXPECT_EQ(report_.at("num_registered").AsInt(), num_images);
  EXPECT_EQ(report_.at("num_models").AsInt(), 1);
  const Reconstruction model = ReadModel(workspace_ + "/sparse/0");
  size_t documentation = 0;
  for (const auto& [id, image] : model.images) {
    documentation += time_of_.count(image.name);
  }
  EXPECT_EQ(documentation, static_cast<size_t>(num_images));
  EXPECT_EQ(model.frames.size(), model.images.size());
  EXPECT_EQ(model.rigs.size(), 1u);
  model.Validate();
}

TEST_F(DualMapperTest, RecoversTheClockOffsetFromAPriorFarOff) {
  const double truth = truth_yaml_["time_offset_s"].as<double>();
  const double prior = report_.at("time_offset_prior_s").AsDouble();
  EXPECT_NEAR(std::abs(prior - truth), 0.3, 1e-6) << "fixture setup";
  const double estimate = report_.at("time_offset_s").AsDouble();
  std::printf("clock offset: truth %.4f s, prior %.4f s, estimate %.4f s\n",
              truth, prior, estimate);
  EXPECT_NEAR(estimate, truth, 0.010);
}

TEST_F(DualMapperTest, RecoversTheExtrinsic) {
  const Eigen::Matrix4d truth = EurocMatrix(truth_yaml_["T_BS_cam2"]);
  const Eigen::Matrix4d estimate = EurocMatrix(report_.at("T_BS_cam2"));
  const double translation_error =
      (truth.block<3, 1>(0, 3) - estimate.block<3, 1>(0, 3)).norm();
  const Eigen::Matrix3d delta =
      truth.block<3, 3>(0, 0).transpose() * estimate.block<3, 3>(0, 0);
  const double rotation_error_deg =
      Eigen::AngleAxisd(delta).angle() * 180.0 / M_PI;
  std::printf("T_dl error: %.2f mm, %.3f deg\n", 1e3 * translation_error,
              rotation_error_deg);
  EXPECT_LT(translation_error, 0.02);
  EXPECT_LT(rotation_error_deg, 0.5);
}

TEST_F(DualMapperTest, CameraPositionsAreMetricAndAccurate) {
  const Reconstruction model = ReadModel(workspace_ + "/sparse/0");
  std::vector<Eigen::Vector3d> estimated, truth;
  for (const auto& [id, image] : model.images) {
    estimated.push_back(image.ProjectionCenter());
    truth.push_back(truth_.at(time_of_.at(image.name)).translation);
  }
  Sim3d truth_from_model;
  ASSERT_TRUE(EstimateAlignment(AlignmentModel::kRigid3, estimated, truth, {},
                                &truth_from_model));
  double sum = 0;
  for (size_t i = 0; i < estimated.size(); ++i) {
    sum += (truth_from_model * estimated[i] - truth[i]).squaredNorm();
  }
  const double rmse = std::sqrt(sum / estimated.size());
  std::printf("documentation camera RMSE (SE3-aligned): %.2f mm\n", 1e3 * rmse);
  EXPECT_LT(rmse, 0.01);
}

TEST_F(DualMapperTest, ColmapReadsTheUnifiedModel) {
  if (!HasColmap()) GTEST_SKIP() << "colmap binary not found on PATH";
  std::string out;
  ASSERT_EQ(RunShell("colmap model_analyzer --path " + workspace_ + "/sparse/0",
                     &out),
            0)
      << out;
  const Reconstruction model = ReadModel(workspace_ + "/sparse/0");
  EXPECT_NE(
      out.find("Registered images: " + std::to_string(model.images.size())),
      std::string::npos)
      << out;
}

// The documented way to look at the result: the GUI with the workspace
// database, the dataset as image root and sparse/0. It runs until killed:
// surviving 8 s with no error in its log is the pass condition.
TEST_F(DualMapperTest, ColmapGuiOpensTheUnifiedModel) {
  if (!HasColmap()) GTEST_SKIP() << "colmap binary not found on PATH";
  std::string log;
  if (RunShell("command -v xvfb-run", &log) != 0) {
    GTEST_SKIP() << "xvfb-run not found";
  }
  const int code = RunShell(
      "timeout 8 xvfb-run -a -s '-screen 0 1280x800x24' colmap gui "
      "--database_path " +
          workspace_ + "/database.db --image_path " + survey_ +
          " --import_path " + workspace_ + "/sparse/0",
      &log);
  EXPECT_EQ(code, 124) << log;
  EXPECT_EQ(log.find("ERROR"), std::string::npos) << log;
  EXPECT_EQ(log.find("Check failed"), std::string::npos) << log;
}

TEST_F(DualMapperTest, ARerunWithoutOverwriteIsRefused) {
  std::string out;
  const int status =
      RunShell(Env("DCSLAM_BINARY") + " dual_bundle_adjuster --dataset_path " +
                   survey_ + " --workspace_path " + workspace_,
               &out);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("--overwrite 1"), std::string::npos) << out;
}

}  // namespace
}  // namespace dcslam
