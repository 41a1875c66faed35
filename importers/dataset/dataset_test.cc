#include "importers/dataset/dataset.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

void WriteCamera(const std::string& root, const std::string& name, int w, int h,
                 int num_images) {
  const std::string dir = JoinPaths(root, name);
  CreateDirs(JoinPaths(dir, "data"));
  SensorConfig c;
  c.rate_hz = 20;
  c.width = w;
  c.height = h;
  c.intrinsics = {100, 100, w / 2.0 - 0.5, h / 2.0 - 0.5};
  c.distortion_coefficients = {0, 0, 0, 0};
  WriteSensorYaml(JoinPaths(dir, "sensor.yaml"), c);
  std::vector<ImageEntry> entries;
  for (int i = 0; i < num_images; ++i) {
    ImageEntry e{1000 + i * 50000000LL, std::to_string(i) + ".png"};
    cv::imwrite(JoinPaths(dir, "data", e.filename),
                cv::Mat(h, w, CV_8UC1, cv::Scalar(i)));
    entries.push_back(e);
  }
  WriteDataCsv(JoinPaths(dir, "data.csv"), entries);
}

TEST(Dataset, LoadsStereoAndDocumentation) {
  const std::string root = CreateTestDir();
  WriteCamera(root, "cam0", 64, 32, 3);
  WriteCamera(root, "cam1", 64, 32, 3);
  WriteCamera(root, "cam2", 80, 40, 2);
  DatasetOptions options;
  options.require_stereo = true;
  options.require_documentation = true;
  const Dataset d = LoadDataset(root, options);
  ASSERT_TRUE(d.cam0 && d.cam1 && d.cam2);
  EXPECT_EQ(d.cam2->ImageName(1), "cam2/data/1.png");
  EXPECT_TRUE(d.warnings.empty());
  EXPECT_EQ(d.Summary().at("cameras").at("cam0").at("num_images").AsInt(), 3);
}

TEST(Dataset, MissingImageIsAWarning) {
  const std::string root = CreateTestDir();
  WriteCamera(root, "cam2", 80, 40, 3);
  std::filesystem::remove(JoinPaths(root, "cam2/data/1.png"));
  const Dataset d = LoadDataset(root, DatasetOptions());
  ASSERT_EQ(d.cam2->images.size(), 2u);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_NE(d.warnings[0].find("1.png"), std::string::npos);
}

TEST(Dataset, ResolutionMismatchIsAnError) {
  const std::string root = CreateTestDir();
  WriteCamera(root, "cam2", 80, 40, 2);
  cv::imwrite(JoinPaths(root, "cam2/data/0.png"), cv::Mat(41, 80, CV_8UC1));
  try {
    LoadDataset(root, DatasetOptions());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("80x41"), std::string::npos)
        << e.what();
  }
}

TEST(Dataset, MissingRequiredCameraAndEmptyFolder) {
  const std::string root = CreateTestDir();
  EXPECT_THROW(LoadDataset(root, DatasetOptions()), Error);
  WriteCamera(root, "cam2", 80, 40, 2);
  DatasetOptions options;
  options.require_stereo = true;
  EXPECT_THROW(LoadDataset(root, options), Error);
  EXPECT_THROW(LoadDataset(JoinPaths(root, "nope"), DatasetOptions()), Error);
}

}  // namespace
}  // namespace dcslam
