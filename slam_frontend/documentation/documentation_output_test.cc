#include "slam_frontend/documentation/documentation_output.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <set>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"
#include "slam_frontend/documentation/documentation_output_test_scene.h"

namespace dcslam {
namespace {

using doc_output_test::ImageColor;
using doc_output_test::ImageName;
using doc_output_test::MakeScene;
using doc_output_test::Scene;

struct Fixture {
  std::string dir;
  Scene scene;
  Workspace workspace;
  Json report;
};

// A workspace whose database already holds localization rows, and the
// scene's run written into it (one landmark of fragment 0 marked bad).
std::unique_ptr<Fixture> WriteScene(uint64_t* bad_landmark = nullptr) {
  const std::string dir = CreateTestDir();
  auto fixture = std::unique_ptr<Fixture>(
      new Fixture{dir, MakeScene(JoinPaths(dir, "dataset"), true),
                  Workspace(JoinPaths(dir, "workspace"), true), Json()});
  {
    Database database(fixture->workspace.DatabasePath());
    doc_output_test::WriteLocalizationRows(&database);
  }
  const auto& keyframe = fixture->scene.run.images[2].keyframe;
  for (size_t i = 0; i < keyframe->size(); ++i) {
    const auto& landmark = keyframe->landmark(i);
    if (landmark != nullptr && landmark->observations().size() >= 3) {
      landmark->bad = true;
      if (bad_landmark != nullptr) *bad_landmark = landmark->id();
      break;
    }
  }
  fixture->report = WriteDocumentationOutputs(
      fixture->workspace, fixture->scene.dataset, fixture->scene.run);
  return fixture;
}

const DocImageRecord& RecordNamed(const Scene& scene, const std::string& name) {
  for (const DocImageRecord& record : scene.run.images) {
    if (record.name == name) return record;
  }
  throw Error("no record " + name);
}

// Database image id -> record, for the documentation images.
std::map<image_t, const DocImageRecord*> RecordsById(const Database& database,
                                                     const Scene& scene) {
  std::map<image_t, const DocImageRecord*> records;
  for (const DocImageRecord& record : scene.run.images) {
    records[database.ReadImageWithName(record.name).image_id] = &record;
  }
  return records;
}

TEST(DocumentationOutput, WritesEveryImageWithFeaturesCameraAndSensor) {
  const auto fixture = WriteScene();
  const Scene& scene = fixture->scene;
  const Database database(fixture->workspace.DatabasePath(),
                          OpenMode::kReadOnly);
  EXPECT_EQ(database.NumImages(), 3 + scene.run.images.size());
  const DatabaseSensor sensor = *database.ReadSensorWithName("cam2");
  EXPECT_EQ(sensor.sensor_id, 2u);
  EXPECT_EQ(sensor.role, kRoleDocumentation);
  EXPECT_EQ(sensor.time_offset_ns, scene.run.time_offset_ns);
  Camera camera = database.ReadCamera(sensor.camera_id);
  EXPECT_EQ(camera.params, scene.camera.params);
  EXPECT_EQ(camera.model_id, CameraModelId::kOpenCV);
  const Rigid3d sensor_from_body =
      scene.dataset.cam2->sensor.body_from_sensor.Inverse();
  EXPECT_LT((sensor.tvec - sensor_from_body.translation).norm(), 1e-12);
  EXPECT_NEAR(std::abs(sensor.qvec(0)), std::abs(sensor_from_body.rotation.w()),
              1e-12);
  for (const auto& [id, record] : RecordsById(database, scene)) {
    const DatabaseImage row = database.ReadImage(id);
    EXPECT_EQ(row.camera_id, sensor.camera_id) << record->name;
    EXPECT_EQ(database.ReadImageTime(id)->sensor_id, 2u);
    EXPECT_EQ(database.ReadImageTime(id)->timestamp_ns, record->timestamp_ns);
    const FeatureKeypointsBlob keypoints = database.ReadKeypoints(id);
    const FeatureDescriptorsBlob descriptors = database.ReadDescriptors(id);
    if (record->features == nullptr) {
      EXPECT_EQ(keypoints.rows(), 0) << record->name;
      continue;
    }
    ASSERT_EQ(keypoints.rows(), static_cast<int>(record->features->size()));
    ASSERT_EQ(keypoints.cols(), 4);
    ASSERT_EQ(descriptors.rows(), keypoints.rows());
    ASSERT_EQ(descriptors.cols(), 32);
    for (int i = 0; i < keypoints.rows(); ++i) {
      EXPECT_EQ(keypoints(i, 0), record->features->keypoints[i].pt.x());
      EXPECT_EQ(keypoints(i, 1), record->features->keypoints[i].pt.y());
      EXPECT_EQ(std::memcmp(descriptors.row(i).data(),
                            record->features->descriptors[i].data(), 32),
                0);
    }
  }
  EXPECT_EQ(fixture->report.at("num_images_written").AsInt(), 13);
  EXPECT_EQ(fixture->report.at("num_images_with_features").AsInt(), 12);
}

TEST(DocumentationOutput, PairsStayInFragmentsAndCarryPoseGeometry) {
  const auto fixture = WriteScene();
  const Scene& scene = fixture->scene;
  const Database database(fixture->workspace.DatabasePath(),
                          OpenMode::kReadOnly);
  const auto records = RecordsById(database, scene);
  std::map<std::pair<image_t, point2D_t>, uint64_t> landmark_of;
  for (const DatabaseTrackElement& el : database.ReadAllLandmarkTracks()) {
    landmark_of[{el.image_id, el.point2D_idx}] = el.landmark_id;
  }
  int num_doc_pairs = 0, num_swapped = 0;
  double worst_rotation = 0, worst_direction = 0;
  for (const auto& [pair_id, geometry] : database.ReadAllTwoViewGeometries()) {
    image_t id1, id2;
    PairIdToImagePair(pair_id, &id1, &id2);
    ASSERT_LT(id1, id2);
    if (records.count(id1) == 0) continue;  // The localization pair.
    ++num_doc_pairs;
    const DocImageRecord& r1 = *records.at(id1);
    const DocImageRecord& r2 = *records.at(id2);
    ASSERT_TRUE(r1.tracked && r2.tracked);
    EXPECT_EQ(r1.fragment_id, r2.fragment_id);
    if (r1.index > r2.index) ++num_swapped;
    EXPECT_EQ(geometry.config, TwoViewGeometry::kCalibrated);
    // Synthetic observations are exact: every shared landmark is an inlier.
    const FeatureMatchesBlob matches = database.ReadMatches(id1, id2);
    EXPECT_EQ(geometry.matches.rows(), matches.rows());
    EXPECT_GE(matches.rows(), 15);
    for (int i = 0; i < matches.rows(); ++i) {
      EXPECT_EQ(landmark_of.at({id1, matches(i, 0)}),
                landmark_of.at({id2, matches(i, 1)}));
    }
    for (int i = 0; i < geometry.matches.rows(); ++i) {
      const uint64_t l1 = landmark_of.at({id1, geometry.matches(i, 0)});
      const uint64_t l2 = landmark_of.at({id2, geometry.matches(i, 1)});
      EXPECT_EQ(l1, l2);
      EXPECT_GE(l1, kDocumentationLandmarkIdOffset);
    }
    const Rigid3d cam2_from_cam1 =
        r2.keyframe->cam_from_world * r1.keyframe->cam_from_world.Inverse();
    const Eigen::Quaterniond q(geometry.qvec(0), geometry.qvec(1),
                               geometry.qvec(2), geometry.qvec(3));
    worst_rotation =
        std::max(worst_rotation, q.angularDistance(cam2_from_cam1.rotation));
    EXPECT_NEAR(geometry.tvec.norm(), 1.0, 1e-9);
    worst_direction = std::max(
        worst_direction,
        (geometry.tvec - cam2_from_cam1.translation.normalized()).norm());
    // E = [t]x R annihilates the true epipolar constraint of a landmark.
    EXPECT_NEAR(geometry.E.norm(), std::sqrt(2.0), 1e-9);
  }
  EXPECT_LT(worst_rotation, 1e-9);
  EXPECT_LT(worst_direction, 1e-9);
  // Fragment 0 (6 images) and 1 (4 images): every pair shares >= 15
  // landmarks here; the pre-existing DOC_00003 row makes its pairs with
  // images 0-2 stored swapped.
  EXPECT_EQ(num_doc_pairs, 15 + 6);
  EXPECT_EQ(num_swapped, 3);
  EXPECT_EQ(database.NumMatchedPairs(), 1u + num_doc_pairs);
  EXPECT_EQ(fixture->report.at("num_verified_pairs").AsInt(), num_doc_pairs);
}

TEST(DocumentationOutput, FragmentRowsAndOffsetLandmarkTracks) {
  uint64_t bad = 0;
  const auto fixture = WriteScene(&bad);
  const Scene& scene = fixture->scene;
  const Database database(fixture->workspace.DatabasePath(),
                          OpenMode::kReadOnly);
  const auto records = RecordsById(database, scene);
  const std::vector<DatabaseFragment> fragments = database.ReadAllFragments();
  EXPECT_EQ(fragments.size(), 11u);  // The tracked images.
  for (const DatabaseFragment& row : fragments) {
    const DocImageRecord& record = *records.at(row.image_id);
    EXPECT_TRUE(record.tracked);
    EXPECT_EQ(row.fragment_id, record.fragment_id);
    EXPECT_TRUE(row.is_keyframe);
  }
  size_t expected = 0;
  for (const DocImageRecord& record : scene.run.images) {
    if (!record.tracked) continue;
    for (const auto& landmark : record.keyframe->landmarks()) {
      expected += landmark != nullptr && !landmark->bad;
    }
  }
  size_t num_doc = 0;
  for (const DatabaseTrackElement& el : database.ReadAllLandmarkTracks()) {
    if (records.count(el.image_id) == 0) {
      EXPECT_LT(el.landmark_id, 10u);  // Localization rows.
      continue;
    }
    ++num_doc;
    ASSERT_GE(el.landmark_id, kDocumentationLandmarkIdOffset);
    const uint64_t id = el.landmark_id - kDocumentationLandmarkIdOffset;
    EXPECT_NE(id, bad);
    const auto& keyframe = records.at(el.image_id)->keyframe;
    EXPECT_EQ(keyframe->landmark(el.point2D_idx)->id(), id);
  }
  EXPECT_EQ(num_doc, expected);
  EXPECT_GT(num_doc, 2000u);
}

TEST(DocumentationOutput, FragmentModelsIndexTheDatabaseKeypoints) {
  uint64_t bad = 0;
  const auto fixture = WriteScene(&bad);
  const Scene& scene = fixture->scene;
  const Database database(fixture->workspace.DatabasePath(),
                          OpenMode::kReadOnly);
  std::map<std::pair<image_t, point2D_t>, uint64_t> landmark_of;
  for (const DatabaseTrackElement& el : database.ReadAllLandmarkTracks()) {
    landmark_of[{el.image_id, el.point2D_idx}] = el.landmark_id;
  }
  EXPECT_FALSE(IsModelDir(fixture->workspace.FragmentDir(2)));  // 1 image.
  for (int fragment = 0; fragment < 2; ++fragment) {
    const Reconstruction model =
        ReadModel(fixture->workspace.FragmentDir(fragment));
    model.Validate();
    EXPECT_EQ(model.images.size(), fragment == 0 ? 6u : 4u);
    for (const auto& [id, image] : model.images) {
      EXPECT_EQ(database.ReadImageWithName(image.name).image_id, id);
      EXPECT_EQ(RecordNamed(scene, image.name).fragment_id, fragment);
      const FeatureKeypointsBlob keypoints = database.ReadKeypoints(id);
      ASSERT_EQ(image.points2D.size(), static_cast<size_t>(keypoints.rows()));
      for (size_t i = 0; i < image.points2D.size(); ++i) {
        EXPECT_EQ(image.points2D[i].xy.x(), keypoints(i, 0));
        EXPECT_EQ(image.points2D[i].xy.y(), keypoints(i, 1));
      }
    }
    // Expected points: non-bad landmarks seen by >= 2 of its images.
    size_t expected = 0;
    for (const auto& landmark : scene.run.map->Landmarks()) {
      if (landmark->bad) continue;
      int views = 0;
      for (const auto& [kf_id, obs] : landmark->observations()) {
        for (const DocImageRecord& record : scene.run.images) {
          views += record.keyframe.get() == obs.keyframe &&
                   record.fragment_id == fragment;
        }
      }
      expected += views >= 2;
    }
    EXPECT_EQ(model.points3D.size(), expected);
    double worst = 0;
    for (const auto& [point_id, point] : model.points3D) {
      std::set<uint64_t> landmarks;
      image_t first = kInvalidImageId;
      for (const TrackElement& el : point.track) {
        landmarks.insert(landmark_of.at({el.image_id, el.point2D_idx}));
        first = std::min(first, el.image_id);
        const Image& image = model.images.at(el.image_id);
        const Eigen::Vector2d projected =
            model.cameras.at(image.camera_id)
                .ImgFromCam(image.cam_from_world * point.xyz);
        worst = std::max(
            worst, (projected - image.points2D[el.point2D_idx].xy).norm());
      }
      EXPECT_EQ(landmarks.size(), 1u);
      EXPECT_NE(*landmarks.begin(), bad + kDocumentationLandmarkIdOffset);
      // Coloured from the first image (by id) seeing it.
      const cv::Vec3b c =
          ImageColor(RecordNamed(scene, model.images.at(first).name).index);
      EXPECT_EQ(point.color, (Eigen::Matrix<uint8_t, 3, 1>(c[2], c[1], c[0])));
    }
    EXPECT_LT(worst, 1e-3);  // Float keypoints, exact landmarks.
  }
}

TEST(DocumentationOutput, RerunReplacesItsRowsAndKeepsLocalization) {
  const auto fixture = WriteScene();
  Scene& scene = fixture->scene;
  const auto counts = [&]() {
    const Database db(fixture->workspace.DatabasePath(), OpenMode::kReadOnly);
    return std::vector<size_t>{db.NumImages(),
                               db.NumCameras(),
                               db.NumKeypoints(),
                               db.NumDescriptors(),
                               db.NumMatchedPairs(),
                               db.NumVerifiedPairs(),
                               db.NumRows("dcslam_fragments"),
                               db.NumRows("dcslam_landmark_tracks"),
                               db.NumRows("dcslam_image_times"),
                               db.NumRows("dcslam_sensors")};
  };
  const std::vector<size_t> first = counts();
  CreateDirs(JoinPaths(fixture->workspace.FragmentsDir(), "9"));
  const Json again =
      WriteDocumentationOutputs(fixture->workspace, scene.dataset, scene.run);
  EXPECT_EQ(counts(), first);
  EXPECT_FALSE(ExistsDir(JoinPaths(fixture->workspace.FragmentsDir(), "9")));
  EXPECT_EQ(again.at("num_matched_pairs").AsInt(),
            fixture->report.at("num_matched_pairs").AsInt());

  // A rerun in which image 5 is no longer tracked drops its pairs, tracks
  // and fragment membership.
  DocImageRecord& fifth = scene.run.images[5];
  ASSERT_EQ(fifth.index, 5u);
  fifth.tracked = false;
  fifth.keyframe.reset();
  fifth.fragment_id = -1;
  WriteDocumentationOutputs(fixture->workspace, scene.dataset, scene.run);
  const Database database(fixture->workspace.DatabasePath(),
                          OpenMode::kReadOnly);
  const image_t id5 = database.ReadImageWithName(ImageName(5)).image_id;
  EXPECT_EQ(database.NumMatchedPairs(), first[4] - 5);
  EXPECT_EQ(database.NumVerifiedPairs(), first[5] - 5);
  for (const DatabaseTrackElement& el : database.ReadAllLandmarkTracks()) {
    EXPECT_NE(el.image_id, id5);
  }
  for (const DatabaseFragment& row : database.ReadAllFragments()) {
    if (row.image_id == id5) {
      EXPECT_EQ(row.fragment_id, kNoFragment);
    }
  }
  EXPECT_EQ(ReadModel(fixture->workspace.FragmentDir(0)).images.size(), 5u);

  // The localization rows are untouched.
  const Camera left = database.ReadCamera(1);
  EXPECT_EQ(left.width, 752u);
  EXPECT_EQ(database.ReadSensorWithName("cam0")->camera_id, 1u);
  size_t num_localization_tracks = 0;
  for (const DatabaseTrackElement& el : database.ReadAllLandmarkTracks()) {
    num_localization_tracks += el.image_id <= 3;
  }
  EXPECT_EQ(num_localization_tracks, 30u);
  for (image_t id = 1; id <= 3; ++id) {
    const FeatureKeypointsBlob keypoints = database.ReadKeypoints(id);
    EXPECT_EQ(keypoints.rows(), 50);
    EXPECT_EQ(keypoints(0, 0), static_cast<float>(id));
    EXPECT_EQ(database.ReadImageTime(id)->sensor_id, 0u);
  }
  EXPECT_EQ(database.ReadTwoViewGeometry(1, 2).matches.rows(), 20);
  EXPECT_EQ(database.ReadTrajectory("localization").size(), 1u);
}

TEST(DocumentationOutput, FragmentModelWithoutColorsIsGrey) {
  const std::string dir = CreateTestDir();
  const Scene scene = MakeScene(JoinPaths(dir, "dataset"), false);
  std::map<uint64_t, image_t> ids;
  for (const DocImageRecord& record : scene.run.images) {
    ids[record.index] = static_cast<image_t>(100 + record.index);
  }
  Reconstruction model = FragmentModel(scene.run, 1, scene.camera, ids);
  EXPECT_EQ(model.images.size(), 4u);
  EXPECT_EQ(model.images.begin()->first, 108u);
  ASSERT_FALSE(model.points3D.empty());
  EXPECT_EQ(model.points3D.begin()->second.color,
            (Eigen::Matrix<uint8_t, 3, 1>::Constant(160)));
  EXPECT_EQ(ColorPointsFromImages(scene.dataset.root, &model).size(), 4u);
  EXPECT_THROW(FragmentModel(scene.run, 5, scene.camera, ids), Error);
}

TEST(DocumentationOutput, PairsWithTooFewInliersAreDegenerate) {
  const std::string dir = CreateTestDir();
  const Scene scene = MakeScene(JoinPaths(dir, "dataset"), false);
  const Workspace workspace(JoinPaths(dir, "workspace"), true);
  DocumentationOutputOptions options;
  options.min_pair_inliers = 100000;
  options.sample_colors = false;
  const Json report =
      WriteDocumentationOutputs(workspace, scene.dataset, scene.run, options);
  EXPECT_EQ(report.at("num_matched_pairs").AsInt(), 21);
  EXPECT_EQ(report.at("num_verified_pairs").AsInt(), 0);
  const Database database(workspace.DatabasePath(), OpenMode::kReadOnly);
  for (const auto& [pair_id, geometry] : database.ReadAllTwoViewGeometries()) {
    EXPECT_EQ(geometry.config, TwoViewGeometry::kDegenerate);
    EXPECT_EQ(geometry.matches.rows(), 0);
  }
  EXPECT_EQ(database.NumVerifiedPairs(), 21u);
}

TEST(DocumentationOutput, BadInputIsAClearError) {
  const std::string dir = CreateTestDir();
  Scene scene = MakeScene(JoinPaths(dir, "dataset"), false);
  const Workspace workspace(JoinPaths(dir, "workspace"), true);
  DocumentationOutputOptions options;
  options.max_epipolar_error_px = 0;
  EXPECT_THROW(options.Check(), Error);
  Dataset no_cam2 = scene.dataset;
  no_cam2.cam2.reset();
  EXPECT_THROW(WriteDocumentationOutputs(workspace, no_cam2, scene.run), Error);
  scene.run.images[1].name = scene.run.images[0].name;
  try {
    WriteDocumentationOutputs(workspace, scene.dataset, scene.run);
    ADD_FAILURE() << "repeated names accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("repeated name"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace dcslam
