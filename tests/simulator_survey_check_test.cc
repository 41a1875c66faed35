// Checks the tiny simulated survey (fixture) against its own ground truth:
// tags rendered from libapriltag's bitmaps are detected where the true poses
// project them, in both cameras.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "colmap_ext/util/file.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/gcp/apriltag_detector.h"

namespace dcslam {
namespace {

std::string SurveyPath() {
  const char* path = std::getenv("DCSLAM_TINY_SURVEY");
  return path ? path : "";
}

struct TrueTag {
  Eigen::Vector3d center;
  std::array<Eigen::Vector3d, 4> corners;
};

std::map<int, TrueTag> ReadTrueTags(const std::string& truth_yaml) {
  const YAML::Node root = YAML::LoadFile(truth_yaml);
  std::map<int, TrueTag> tags;
  for (const YAML::Node& t : root["tags"]) {
    TrueTag tag;
    tag.center = {t["x"].as<double>(), t["y"].as<double>(),
                  t["z"].as<double>()};
    for (int k = 0; k < 4; ++k) {
      for (int i = 0; i < 3; ++i)
        tag.corners[k][i] = t["corners"][k][i].as<double>();
    }
    tags[t["id"].as<int>()] = tag;
  }
  return tags;
}

struct CornerStats {
  int detections = 0;
  double max_error_px = 0.0;
  double sum_error_px = 0.0;
  int corners = 0;
  std::set<int> ids;
};

// Detects tags in every `step`-th image and compares corners with the
// projections of the true corners through the true pose.
CornerStats CheckCamera(const Dataset& dataset, const CameraStream& stream,
                        const std::vector<TimedPose>& truth,
                        const std::map<int, TrueTag>& tags, int step,
                        double quad_decimate) {
  const Camera camera = stream.sensor.ToColmapCamera();
  AprilTagDetectorOptions options;
  options.quad_decimate = quad_decimate;
  const AprilTagDetector detector(options);
  CornerStats stats;
  EXPECT_EQ(truth.size(), stream.images.size());
  for (size_t i = 0; i < stream.images.size(); i += step) {
    const cv::Mat gray = cv::imread(dataset.AbsolutePath(stream.ImageName(i)),
                                    cv::IMREAD_GRAYSCALE);
    EXPECT_FALSE(gray.empty()) << stream.ImageName(i);
    const Rigid3d cam_from_world = truth[i].world_from_cam.Inverse();
    for (const AprilTagDetection& det : detector.Detect(gray)) {
      EXPECT_TRUE(tags.count(det.id)) << "unexpected tag " << det.id;
      if (!tags.count(det.id)) continue;
      // A tag cut by the image border is detected with extrapolated corners;
      // only fully visible tags are compared.
      bool inside = true;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d uv =
            camera.ImgFromCam(cam_from_world * tags.at(det.id).corners[k]);
        inside &= uv.x() > 3 && uv.y() > 3 && uv.x() < camera.width - 3 &&
                  uv.y() < camera.height - 3;
      }
      if (!inside) continue;
      ++stats.detections;
      stats.ids.insert(det.id);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p = cam_from_world * tags.at(det.id).corners[k];
        const double error = (camera.ImgFromCam(p) - det.corners[k]).norm();
        if (std::getenv("DCSLAM_DEBUG")) {
          std::cout << stream.name << " " << i << " tag " << det.id
                    << " corner " << k << " true "
                    << camera.ImgFromCam(p).transpose() << " det "
                    << det.corners[k].transpose() << "\n";
        }
        stats.max_error_px = std::max(stats.max_error_px, error);
        stats.sum_error_px += error;
        ++stats.corners;
      }
    }
  }
  return stats;
}

class TinySurvey : public testing::Test {
 protected:
  void SetUp() override {
    if (SurveyPath().empty() || !ExistsDir(SurveyPath())) {
      GTEST_SKIP() << "DCSLAM_TINY_SURVEY is not set (run through ctest)";
    }
  }
};

TEST_F(TinySurvey, TagCornersMatchTrueProjectionsInBothCameras) {
  DatasetOptions options;
  options.require_stereo = true;
  options.require_documentation = true;
  const Dataset dataset = LoadDataset(SurveyPath(), options);
  const auto tags =
      ReadTrueTags(JoinPaths(SurveyPath(), "groundtruth/truth.yaml"));
  ASSERT_EQ(tags.size(), 9u);

  const CornerStats doc = CheckCamera(dataset, *dataset.cam2,
                                      dataset.groundtruth_cam2, tags, 1, 2.0);
  std::cout << "documentation: " << doc.detections << " detections, "
            << doc.ids.size() << " tags, corner error mean "
            << doc.sum_error_px / std::max(doc.corners, 1) << " px, max "
            << doc.max_error_px << " px\n";
  // Every placed tag is seen, and nothing else.
  EXPECT_EQ(doc.ids.size(), tags.size());
  EXPECT_GT(doc.detections, 20);
  EXPECT_LT(doc.max_error_px, 1.0);

  const CornerStats loc = CheckCamera(dataset, *dataset.cam0,
                                      dataset.groundtruth_cam0, tags, 3, 1.0);
  std::cout << "localization: " << loc.detections << " detections, "
            << loc.ids.size() << " tags, corner error mean "
            << loc.sum_error_px / std::max(loc.corners, 1) << " px, max "
            << loc.max_error_px << " px\n";
  EXPECT_GT(loc.detections, 10);
  EXPECT_LT(loc.max_error_px, 1.0);
}

TEST_F(TinySurvey, GcpFileHoldsNoisyTrueCentres) {
  const Dataset dataset = LoadDataset(SurveyPath(), DatasetOptions());
  const auto tags =
      ReadTrueTags(JoinPaths(SurveyPath(), "groundtruth/truth.yaml"));
  ASSERT_EQ(dataset.gcps.size(), tags.size());
  for (const GroundControlPoint& g : dataset.gcps) {
    ASSERT_TRUE(tags.count(g.tag_id));
    // 3 mm survey noise per axis: 5 sigma bound.
    EXPECT_LT((g.xyz - tags.at(g.tag_id).center).norm(), 0.026);
    EXPECT_NEAR(g.sigma, 0.003, 1e-12);
  }
}

}  // namespace
}  // namespace dcslam
