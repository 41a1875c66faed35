// `dcslam gcp_evaluator` on the tiny survey mapped by dual_mapper (CTest
// fixture tiny_dual): the placed tags are found, back-projection from the
// true poses lands within 5 mm of the true tag centres, the mapped model's
// inter-tag distances match the truth, the outputs are complete, and bad
// input gets clear messages.
#include "slam_frontend/gcp/gcp_evaluator.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/testing.h"
#include "exporters/ply/ply.h"
#include "tests/survey_test_util.h"

namespace dcslam {
namespace {

class GcpEvaluatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    survey_ = Env("DCSLAM_TINY_SURVEY");
    mapped_ = Env("DCSLAM_TINY_DUAL_WORKSPACE");
    if (!ExistsFile(mapped_ + "/reports/dual_mapper.json")) {
      GTEST_SKIP() << "no dual-mapped tiny survey (fixture tiny_dual)";
    }
    const YAML::Node truth =
        YAML::LoadFile(survey_ + "/groundtruth/truth.yaml");
    for (const YAML::Node& t : truth["tags"]) {
      true_tags_[t["id"].as<int>()] = Eigen::Vector3d(
          t["x"].as<double>(), t["y"].as<double>(), t["z"].as<double>());
    }
    tag_size_m_ = truth["tag_size_m"].as<double>();
  }

  // Runs the command into a fresh workspace; returns its exit code.
  int Evaluate(const std::string& workspace, const std::string& extra,
               std::string* output) const {
    return RunShell(DcslamBinary() + " gcp_evaluator --dataset_path " +
                        survey_ + " --workspace_path " + workspace +
                        " --input_path " + mapped_ + "/sparse/0 " + extra,
                    output);
  }

  Json Report(const std::string& workspace) const {
    return Json::Parse(ReadTextFile(workspace + "/reports/gcp_evaluator.json"));
  }

  std::string survey_, mapped_;
  std::map<int, Eigen::Vector3d> true_tags_;
  double tag_size_m_ = 0.0;
};

TEST_F(GcpEvaluatorTest, MappedModelMatchesTheTruth) {
  const std::string ws = CreateTestDir() + "/ws";
  std::string out;
  ASSERT_EQ(
      Evaluate(ws,
               "--GcpEvaluator.reference_path " + survey_ +
                   "/groundtruth/gcp_true.csv --GcpEvaluator.tag_size_m " +
                   std::to_string(tag_size_m_),
               &out),
      0)
      << out;
  const Json r = Report(ws);
  // Detected ids are exactly those placed.
  std::set<int> detected, placed;
  for (size_t k = 0; k < r.at("tags").size(); ++k) {
    detected.insert(r.at("tags")[k].at("tag_id").AsInt());
  }
  for (const auto& [id, xyz] : true_tags_) placed.insert(id);
  EXPECT_EQ(detected, placed);
  EXPECT_EQ(r.at("num_tags_matched").AsInt(),
            static_cast<int64_t>(placed.size()));
  const int64_t n = placed.size();
  EXPECT_EQ(r.at("num_pairs").AsInt(), n * (n - 1) / 2);
  // Metric map, 1-2 mm camera error: distances of 0.4-2.2 m within 0.5%.
  EXPECT_LT(r.at("mean_abs_relative_error").AsDouble(), 0.003);
  EXPECT_LT(r.at("max_abs_relative_error").AsDouble(), 0.01);
  EXPECT_NEAR(r.at("slope").AsDouble(), 1.0, 0.003);
  EXPECT_GT(r.at("r2").AsDouble(), 0.999);
  EXPECT_LT(r.at("helmert").at("rms_m").AsDouble(), 0.004);
  EXPECT_NEAR(r.at("side_length").at("mean_relative_error").AsDouble(), 0.0,
              0.005);
  EXPECT_TRUE(r.at("warnings").size() == 0) << r.at("warnings").Dump();

  // Outputs: mesh, tables, plot, georeferenced model.
  const PlyMesh mesh = ReadPlyMesh(ws + "/gcp/mesh.ply");
  EXPECT_GT(mesh.faces.size(), 100u);
  EXPECT_EQ(static_cast<int64_t>(mesh.faces.size()),
            r.at("mesh").at("num_triangles").AsInt());
  int rows = 0;
  ForEachDataLine(ws + "/gcp/distances.csv",
                  [&](const std::string&, int) { ++rows; });
  EXPECT_EQ(rows, n * (n - 1) / 2 + 1);  // + header.
  const cv::Mat plot = cv::imread(ws + "/gcp/distances.png");
  EXPECT_FALSE(plot.empty());
  EXPECT_TRUE(ExistsFile(ws + "/gcp/tags.csv"));
  EXPECT_TRUE(ExistsFile(ws + "/gcp/detections.csv"));
  // The georeferenced model sits in the truth frame: its cameras on the
  // true documentation poses.
  const Reconstruction geo = ReadModel(ws + "/gcp/georeferenced");
  const DocumentationTruth truth = LoadDocumentationTruth(survey_);
  double sum_sq = 0.0;
  for (const auto& [id, image] : geo.images) {
    const Rigid3d& world_from_cam =
        truth.world_from_cam.at(truth.time_of.at(image.name));
    sum_sq +=
        (image.ProjectionCenter() - world_from_cam.translation).squaredNorm();
  }
  EXPECT_LT(std::sqrt(sum_sq / geo.images.size()), 0.006);
  if (HasColmap()) {  // COLMAP reads the georeferenced model.
    EXPECT_EQ(
        RunShell("colmap model_analyzer --path " + ws + "/gcp/georeferenced",
                 &out),
        0)
        << out;
    EXPECT_NE(
        out.find("Registered images: " + std::to_string(geo.images.size())),
        std::string::npos)
        << out;
  }

  // A rerun into the same workspace is refused without --overwrite, and
  // evaluating the command's own output (which it replaces) always.
  EXPECT_NE(Evaluate(ws, "", &out), 0);
  EXPECT_NE(out.find("--overwrite"), std::string::npos) << out;
  EXPECT_NE(
      RunShell(DcslamBinary() + " gcp_evaluator --dataset_path " + survey_ +
                   " --workspace_path " + ws + " --overwrite 1 --input_path " +
                   ws + "/gcp/georeferenced",
               &out),
      0);
  EXPECT_NE(out.find("replaces"), std::string::npos) << out;
  EXPECT_TRUE(ExistsDir(ws + "/gcp/georeferenced"));
}

// Back-projection from the true poses onto a mesh of the map's points in the
// truth frame: within 5 mm of the true tag centres.
TEST_F(GcpEvaluatorTest, TruePosesBackProjectWithin5mm) {
  Reconstruction model = ReadModel(mapped_ + "/sparse/0");
  const DocumentationTruth truth = LoadDocumentationTruth(survey_);
  std::vector<Eigen::Vector3d> mapped, true_centers;
  for (const auto& [id, image] : model.images) {
    mapped.push_back(image.ProjectionCenter());
    true_centers.push_back(
        truth.world_from_cam.at(truth.time_of.at(image.name)).translation);
  }
  Sim3d truth_from_model;
  ASSERT_TRUE(EstimateAlignment(AlignmentModel::kSim3, mapped, true_centers, {},
                                &truth_from_model));
  model.Transform(truth_from_model);
  for (auto& [id, image] : model.images) {
    image.cam_from_world =
        truth.world_from_cam.at(truth.time_of.at(image.name)).Inverse();
  }
  GcpEvaluatorOptions options;
  std::vector<std::string> warnings;
  const ImageDetections detections =
      DetectTagsInModel(model, survey_, options.detector, 2, &warnings);
  EXPECT_TRUE(warnings.empty());
  const SurfaceMesh mesh = FitModelSurface(model, "aligned", options);
  for (const std::string source : {"mesh", "triangulation"}) {
    options.localizer.position_source = source;
    const std::vector<TagEstimate> tags =
        LocalizeTags(model, detections, mesh, options.localizer);
    ASSERT_EQ(tags.size(), true_tags_.size());
    for (const TagEstimate& t : tags) {
      ASSERT_TRUE(t.usable) << t.tag_id;
      EXPECT_EQ(t.source, source);
      const double err = (t.center - true_tags_.at(t.tag_id)).norm();
      EXPECT_LT(err, 0.005) << source << ", tag " << t.tag_id;
      EXPECT_LT(t.spread_rms, 0.005) << source << ", tag " << t.tag_id;
      EXPECT_NEAR(t.side_length, tag_size_m_, 0.002)
          << source << ", tag " << t.tag_id;
    }
  }
}

TEST_F(GcpEvaluatorTest, ReportsReferenceMismatchesClearly) {
  const std::string dir = CreateTestDir();
  // Default reference DATASET/gcp.csv (3 mm survey noise) copied without
  // its first tag and with a tag that is not in the survey.
  const std::vector<GroundControlPoint> gcps = ReadGcpCsv(survey_ + "/gcp.csv");
  std::vector<GroundControlPoint> edited(gcps.begin() + 1, gcps.end());
  GroundControlPoint extra;
  extra.tag_id = 400;
  extra.xyz = Eigen::Vector3d(5, 5, 0);
  extra.sigma = 0.01;
  edited.push_back(extra);
  WriteGcpCsv(dir + "/edited.csv", edited);
  std::string out;
  ASSERT_EQ(
      Evaluate(dir + "/ws",
               "--GcpEvaluator.reference_path " + dir + "/edited.csv", &out),
      0)
      << out;
  const Json r = Report(dir + "/ws");
  EXPECT_EQ(r.at("num_tags_matched").AsInt(),
            static_cast<int64_t>(gcps.size() - 1));
  EXPECT_EQ(r.at("tags_unreferenced").size(), 1u);
  EXPECT_EQ(r.at("tags_unreferenced")[0].AsInt(), gcps[0].tag_id);
  EXPECT_EQ(r.at("tags_unseen")[0].AsInt(), 400);
  EXPECT_NE(out.find("missing from"), std::string::npos) << out;
  EXPECT_NE(out.find("not located"), std::string::npos) << out;
  EXPECT_LT(r.at("mean_abs_relative_error").AsDouble(), 0.01);

  // Tags with too few views are reported, not compared; no crash.
  ASSERT_EQ(Evaluate(dir + "/ws2", "--GcpEvaluator.min_views 100000", &out), 0)
      << out;
  const Json few = Report(dir + "/ws2");
  EXPECT_EQ(few.at("num_tags_matched").AsInt(), 0);
  EXPECT_TRUE(few.at("slope").is_null());
  EXPECT_NE(out.find("--GcpEvaluator.min_views"), std::string::npos) << out;

  // A reference file that does not exist.
  EXPECT_NE(
      Evaluate(dir + "/ws3",
               "--GcpEvaluator.reference_path " + dir + "/none.csv", &out),
      0);
  EXPECT_NE(out.find(dir + "/none.csv"), std::string::npos) << out;
}

TEST_F(GcpEvaluatorTest, EmptyMapIsAClearError) {
  const std::string dir = CreateTestDir();
  Reconstruction model = ReadModel(mapped_ + "/sparse/0");
  model.points3D.clear();
  for (auto& [id, image] : model.images) {
    for (Point2D& p : image.points2D) p.point3D_id = kInvalidPoint3DId;
  }
  CreateDirs(dir + "/empty");
  WriteModel(model, dir + "/empty");
  std::string out;
  EXPECT_NE(RunShell(DcslamBinary() + " gcp_evaluator --dataset_path " +
                         survey_ + " --workspace_path " + dir +
                         "/ws --input_path " + dir + "/empty",
                     &out),
            0);
  EXPECT_NE(out.find(dir + "/empty"), std::string::npos) << out;
  EXPECT_NE(out.find("no 3D points"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/ws/gcp"));
}

}  // namespace
}  // namespace dcslam
