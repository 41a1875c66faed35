// `dcslam documentation_mapper` on the tiny survey (CTest fixture
// tiny_mapping: localization_mapper then documentation_mapper into
// DCSLAM_TINY_WORKSPACE): every image accounted for, fragments that match
// the ground truth, and a database stock COLMAP maps on its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/testing.h"
#include "importers/dataset/dataset.h"
#include "tests/survey_test_util.h"

namespace dcslam {
namespace {

class DocumentationMapperTest : public ::testing::Test {
 protected:
  void SetUp() override {
    survey_ = Env("DCSLAM_TINY_SURVEY");
    workspace_ = Env("DCSLAM_TINY_WORKSPACE");
    if (!ExistsFile(workspace_ + "/reports/documentation_mapper.json")) {
      GTEST_SKIP() << "no mapped tiny survey (fixture tiny_mapping)";
    }
    DocumentationTruth truth = LoadDocumentationTruth(survey_);
    dataset_ = std::move(truth.dataset);
    time_of_ = std::move(truth.time_of);
    truth_ = std::move(truth.world_from_cam);
    report_ = Json::Parse(
        ReadTextFile(workspace_ + "/reports/documentation_mapper.json"));
  }

  // Sim3 of a model's camera centres onto the true ones.
  struct Fit {
    Sim3d truth_from_model;
    double rmse = 0, extent = 0;
    size_t num_images = 0;
  };
  Fit AlignToTruth(const Reconstruction& model) {
    std::vector<Eigen::Vector3d> estimated, truth;
    for (const auto& [id, image] : model.images) {
      estimated.push_back(image.cam_from_world.Inverse().translation);
      truth.push_back(truth_.at(time_of_.at(image.name)).translation);
    }
    Fit fit;
    fit.num_images = estimated.size();
    EXPECT_TRUE(EstimateAlignment(AlignmentModel::kSim3, estimated, truth, {},
                                  &fit.truth_from_model));
    for (size_t i = 0; i < estimated.size(); ++i) {
      fit.rmse +=
          (fit.truth_from_model * estimated[i] - truth[i]).squaredNorm();
      for (size_t j = i + 1; j < truth.size(); ++j) {
        fit.extent = std::max(fit.extent, (truth[i] - truth[j]).norm());
      }
    }
    fit.rmse = std::sqrt(fit.rmse / estimated.size());
    return fit;
  }

  std::string survey_, workspace_;
  Dataset dataset_;
  std::map<std::string, int64_t> time_of_;
  std::map<int64_t, Rigid3d> truth_;
  Json report_;
};

TEST_F(DocumentationMapperTest, EveryImageIsInAFragmentOrExplained) {
  const int64_t num_images = dataset_.cam2->images.size();
  EXPECT_EQ(report_.at("num_images").AsInt(), num_images);
  int64_t in_fragments = 0;
  const Json& fragments = report_.at("fragments");
  for (size_t k = 0; k < fragments.size(); ++k) {
    in_fragments += fragments[k].at("num_images").AsInt();
  }
  EXPECT_EQ(in_fragments, report_.at("num_tracked").AsInt());
  const Json& untracked = report_.at("untracked");
  EXPECT_EQ(in_fragments + static_cast<int64_t>(untracked.size()), num_images);
  for (size_t k = 0; k < untracked.size(); ++k) {
    EXPECT_FALSE(untracked[k].at("reason").AsString().empty())
        << untracked[k].at("name").AsString();
  }
  EXPECT_GE(in_fragments, 0.95 * num_images);
}

TEST_F(DocumentationMapperTest, FragmentsMatchTheGroundTruth) {
  const Json& fragments = report_.at("fragments");
  ASSERT_GE(fragments.size(), 1u);
  for (size_t k = 0; k < fragments.size(); ++k) {
    const Json& fragment = fragments[k];
    const int64_t id = fragment.at("id").AsInt();
    if (fragment.at("num_images").AsInt() < 3) continue;
    const Reconstruction model =
        ReadModel(workspace_ + "/fragments/" + std::to_string(id));
    const Fit fit = AlignToTruth(model);
    const double scale = fit.truth_from_model.scale;
    std::printf(
        "fragment %ld: %zu images, rmse %.4f m of extent %.3f m (%.3f%%), "
        "scale %.4f (while tracked %.4f)\n",
        static_cast<long>(id), fit.num_images, fit.rmse, fit.extent,
        100 * fit.rmse / fit.extent, scale,
        scale * fragment.at("scale_correction").AsDouble());
    EXPECT_LT(fit.rmse, 0.02 * fit.extent) << id;
    // The fragment as written, and as tracking carried it before the
    // final rescale, are metric within 10%.
    EXPECT_NEAR(scale, 1.0, 0.10) << id;
    EXPECT_NEAR(scale * fragment.at("scale_correction").AsDouble(), 1.0, 0.10)
        << id;
  }
}

TEST_F(DocumentationMapperTest, DatabaseHoldsTheDocumentationImages) {
  Database database(workspace_ + "/database.db", OpenMode::kReadOnly);
  const Camera expected = dataset_.cam2->sensor.ToColmapCamera(1);
  std::map<image_t, std::string> doc_images;
  for (const DatabaseImage& image : database.ReadAllImages()) {
    if (time_of_.count(image.name)) doc_images[image.image_id] = image.name;
  }
  ASSERT_EQ(doc_images.size(), dataset_.cam2->images.size());
  const Camera camera = database.ReadCamera(
      database.ReadImage(doc_images.begin()->first).camera_id);
  EXPECT_EQ(camera.model_id, expected.model_id);
  EXPECT_EQ(camera.params, expected.params);
  for (const auto& [id, name] : doc_images) {
    const FeatureKeypointsBlob keypoints = database.ReadKeypoints(id);
    const FeatureDescriptorsBlob descriptors = database.ReadDescriptors(id);
    EXPECT_GT(keypoints.rows(), 500) << name;
    EXPECT_EQ(descriptors.rows(), keypoints.rows()) << name;
    EXPECT_EQ(descriptors.cols(), 32) << name;
  }
  size_t calibrated = 0;
  for (const auto& [pair, geometry] : database.ReadAllTwoViewGeometries()) {
    if (geometry.config == 2) ++calibrated;
  }
  EXPECT_GE(calibrated, doc_images.size());
  EXPECT_EQ(static_cast<int64_t>(database.ReadAllFragments().size()),
            report_.at("num_tracked").AsInt());
}

// Stock COLMAP maps our database alone (its own incremental mapper on our
// two-view geometries), which proves the database is valid COLMAP input;
// point_triangulator and bundle_adjuster accept a fragment model.
TEST_F(DocumentationMapperTest, StockColmapMapsTheDatabase) {
  if (!HasColmap()) GTEST_SKIP() << "colmap binary not found on PATH";
  const std::string dir = CreateTestDir();
  std::string out;
  ASSERT_EQ(RunShell("cp " + workspace_ + "/database.db " + dir +
                         "/database.db && mkdir -p " + dir + "/mapped " + dir +
                         "/triangulated " + dir + "/adjusted",
                     &out),
            0)
      << out;
  ASSERT_EQ(RunShell("colmap mapper --database_path " + dir +
                         "/database.db --image_path " + survey_ +
                         " --output_path " + dir + "/mapped",
                     &out),
            0)
      << out;
  const Reconstruction mapped = ReadModel(dir + "/mapped/0");
  size_t registered = 0;
  for (const auto& [id, image] : mapped.images) {
    registered += time_of_.count(image.name);
  }
  EXPECT_GE(registered, 0.9 * dataset_.cam2->images.size());
  const Fit fit = AlignToTruth(mapped);
  EXPECT_LT(fit.rmse, 0.02 * fit.extent);

  const std::string fragment = workspace_ + "/fragments/0";
  ASSERT_EQ(
      RunShell("colmap point_triangulator --database_path " + dir +
                   "/database.db --image_path " + survey_ + " --input_path " +
                   fragment + " --output_path " + dir + "/triangulated",
               &out),
      0)
      << out;
  EXPECT_GT(ReadModel(dir + "/triangulated").points3D.size(), 1000u);
  ASSERT_EQ(RunShell("colmap bundle_adjuster --input_path " + fragment +
                         " --output_path " + dir + "/adjusted",
                     &out),
            0)
      << out;
  EXPECT_EQ(ReadModel(dir + "/adjusted").images.size(),
            ReadModel(fragment).images.size());
}

TEST_F(DocumentationMapperTest, RefusesToReplaceOutputsWithoutOverwrite) {
  std::string out;
  ASSERT_NE(RunShell(DcslamBinary() + " documentation_mapper --dataset_path " +
                         survey_ + " --workspace_path " + workspace_,
                     &out),
            0);
  EXPECT_NE(out.find("--overwrite"), std::string::npos) << out;
}

TEST(DocumentationMapperCli, NeedsTheLocalizationWorkspace) {
  const std::string survey = Env("DCSLAM_TINY_SURVEY");
  if (!ExistsDir(survey)) GTEST_SKIP() << "no DCSLAM_TINY_SURVEY";
  std::string out;
  ASSERT_NE(RunShell(DcslamBinary() + " documentation_mapper --dataset_path " +
                         survey + " --workspace_path " + CreateTestDir() +
                         "/empty_ws",
                     &out),
            0);
  EXPECT_NE(out.find("localization_mapper"), std::string::npos) << out;
}

}  // namespace
}  // namespace dcslam
