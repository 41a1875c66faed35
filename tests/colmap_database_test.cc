// Our readers on a database and model produced by stock COLMAP 3.8
// (feature_extractor, exhaustive_matcher, mapper) from rendered images.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

// A textured ground plane seen from above by a camera sliding sideways:
// each view is a translated crop of one large multi-scale noise texture.
void RenderImages(const std::string& dir, int num_images) {
  std::mt19937 rng(11);
  cv::Mat texture(900, 1800, CV_32F, cv::Scalar(0));
  for (int scale : {2, 6, 18}) {
    cv::Mat noise(texture.rows / scale + 1, texture.cols / scale + 1, CV_32F);
    cv::randu(noise, 0.0f, 1.0f);
    cv::Mat up;
    cv::resize(noise, up, texture.size(), 0, 0, cv::INTER_CUBIC);
    texture += up;
  }
  cv::normalize(texture, texture, 0, 255, cv::NORM_MINMAX);
  texture.convertTo(texture, CV_8U);
  for (int i = 0; i < num_images; ++i) {
    const cv::Rect crop(100 + i * 110, 150, 640, 480);
    char name[32];
    std::snprintf(name, sizeof(name), "img_%02d.png", i);
    cv::imwrite(JoinPaths(dir, name), texture(crop));
  }
}

TEST(ColmapDatabase, ReadsWhatStockColmapWrites) {
  if (!HasColmap()) GTEST_SKIP() << "colmap binary not found on PATH";
  const std::string dir = CreateTestDir();
  const std::string images = JoinPaths(dir, "images");
  const std::string db_path = JoinPaths(dir, "database.db");
  const std::string sparse = JoinPaths(dir, "sparse");
  CreateDirs(images);
  CreateDirs(sparse);
  RenderImages(images, 6);
  std::string log;
  ASSERT_EQ(RunShell("colmap feature_extractor --database_path " + db_path +
                         " --image_path " + images +
                         " --ImageReader.single_camera 1"
                         " --ImageReader.camera_model SIMPLE_PINHOLE"
                         " --ImageReader.camera_params 500,320,240"
                         " --SiftExtraction.use_gpu 0"
                         " --SiftExtraction.max_num_features 1024",
                     &log),
            0)
      << log;
  ASSERT_EQ(RunShell("colmap exhaustive_matcher --database_path " + db_path +
                         " --SiftMatching.use_gpu 0",
                     &log),
            0)
      << log;
  ASSERT_EQ(
      RunShell("colmap mapper --database_path " + db_path + " --image_path " +
                   images + " --output_path " + sparse +
                   " --Mapper.ba_refine_focal_length 0"
                   " --Mapper.ba_refine_extra_params 0",
               &log),
      0)
      << log;

  Database db(db_path, OpenMode::kReadOnly);
  EXPECT_EQ(db.NumCameras(), 1u);
  ASSERT_EQ(db.NumImages(), 6u);
  const Camera camera = db.ReadAllCameras().at(0);
  EXPECT_EQ(camera.model_id, CameraModelId::kSimplePinhole);
  EXPECT_EQ(camera.params, (std::vector<double>{500, 320, 240}));
  size_t total_keypoints = 0;
  for (const DatabaseImage& image : db.ReadAllImages()) {
    const FeatureKeypointsBlob kp = db.ReadKeypoints(image.image_id);
    const FeatureDescriptorsBlob desc = db.ReadDescriptors(image.image_id);
    EXPECT_EQ(kp.cols(), 6);
    EXPECT_EQ(desc.cols(), 128);
    EXPECT_EQ(kp.rows(), desc.rows());
    EXPECT_GT(kp.rows(), 100);
    total_keypoints += kp.rows();
  }
  EXPECT_EQ(db.NumKeypoints(), total_keypoints);
  EXPECT_GT(db.NumVerifiedPairs(), 5u);
  for (const auto& [pair_id, geometry] : db.ReadAllTwoViewGeometries()) {
    image_t id1, id2;
    PairIdToImagePair(pair_id, &id1, &id2);
    EXPECT_LT(id1, id2);
    const FeatureKeypointsBlob kp1 = db.ReadKeypoints(id1);
    for (int m = 0; m < geometry.matches.rows(); ++m) {
      EXPECT_LT(geometry.matches(m, 0), static_cast<point2D_t>(kp1.rows()));
    }
  }

  // The model names the database's images and keypoints.
  const Reconstruction rec = ReadModel(JoinPaths(sparse, "0"));
  EXPECT_GE(rec.images.size(), 5u);
  EXPECT_GT(rec.points3D.size(), 100u);
  for (const auto& [id, image] : rec.images) {
    EXPECT_EQ(db.ReadImage(id).name, image.name);
    EXPECT_EQ(image.points2D.size(),
              static_cast<size_t>(db.ReadKeypoints(id).rows()));
  }
}

}  // namespace
}  // namespace dcslam
