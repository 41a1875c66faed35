#include "slam_frontend/linking/link_pairs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <set>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/testing.h"
#include "slam_frontend/linking/fragment_linker.h"
#include "slam_frontend/linking/link_test_scene.h"

namespace dcslam {
namespace {

using link_test::MakeScene;
using link_test::Scene;

constexpr image_t kLocalizationImage = 1000;

Eigen::Quaterniond FromQvec(const Eigen::Vector4d& q) {
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3));
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = a.normalized().dot(b.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

TwoViewGeometry Marker(int config) {
  TwoViewGeometry geometry;
  geometry.config = config;
  geometry.matches.resize(2, 2);
  geometry.matches << 0, 1, 2, 3;
  geometry.qvec = Eigen::Vector4d(1, 0, 0, 0);
  geometry.tvec = Eigen::Vector3d(0.6, 0, 0.8);
  return geometry;
}

struct Errors {
  std::vector<double> rotation_deg, direction_deg;
  int calibrated = 0;
  double Median(std::vector<double> v) const {
    if (v.empty()) return 0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }
  double Max(const std::vector<double>& v) const {
    return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
  }
};

class LinkPairsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = std::make_unique<Scene>(MakeScene());
    linked_ = std::make_unique<Reconstruction>(scene_->model);
    LinkFragments(scene_->group_of_image, scene_->features,
                  FragmentLinkerOptions(), linked_.get());
  }
  static void TearDownTestSuite() {
    scene_.reset();
    linked_.reset();
  }

  void SetUp() override { path_ = CreateTestDir() + "/database.db"; }

  // The documentation images with features and times, a localization
  // image paired with image 1, a within-group pair and one cross-group
  // pair that already have rows.
  void MakeDatabase(bool with_sensor = true) {
    const Scene& scene = *scene_;
    Database db(path_);
    db.WriteCamera(scene.camera, true);
    Camera pinhole = Camera::CreateFromModelName(2, "PINHOLE", 400, 640, 360);
    db.WriteCamera(pinhole, true);
    DatabaseSensor cam2;
    cam2.sensor_id = 2;
    cam2.name = "cam2";
    // Without the documentation role, no image may be paired.
    cam2.role = with_sensor ? kRoleDocumentation : kRoleLocalizationRight;
    cam2.camera_id = 1;
    db.WriteSensor(cam2);
    DatabaseSensor cam0;
    cam0.sensor_id = 0;
    cam0.name = "cam0";
    cam0.role = kRoleLocalizationLeft;
    cam0.camera_id = 2;
    db.WriteSensor(cam0);
    std::vector<DatabaseImageTime> times;
    for (const auto& [id, image] : scene.model.images) {
      DatabaseImage row;
      row.image_id = id;
      row.name = image.name;
      row.camera_id = 1;
      db.WriteImage(row, true);
      db.WriteKeypoints(id, scene.features.at(id).keypoints);
      db.WriteDescriptors(id, scene.features.at(id).descriptors);
      times.push_back({id, 2, 1000 * static_cast<int64_t>(id)});
    }
    DatabaseImage loc;
    loc.image_id = kLocalizationImage;
    loc.name = "cam0/data/0.png";
    loc.camera_id = 2;
    db.WriteImage(loc, true);
    db.WriteKeypoints(kLocalizationImage, FeatureKeypointsBlob::Zero(10, 4));
    times.push_back({kLocalizationImage, 0, 0});
    db.WriteImageTimes(times);
    const FeatureMatchesBlob two = Marker(2).matches;
    db.WriteMatches(1, kLocalizationImage, two);
    db.WriteTwoViewGeometry(1, kLocalizationImage, Marker(2));
    db.WriteMatches(1, 2, two);  // Same group (0).
    db.WriteTwoViewGeometry(1, 2, Marker(2));
    existing_ = BusiestCrossPair();
    db.WriteMatches(existing_.first, existing_.second, two);
    db.WriteTwoViewGeometry(existing_.first, existing_.second, Marker(3));
  }

  // The cross-group pair sharing the most landmarks after linking.
  std::pair<image_t, image_t> BusiestCrossPair() const {
    std::map<std::pair<image_t, image_t>, int> shared;
    for (const auto& [id, point] : linked_->points3D) {
      for (const TrackElement& a : point.track) {
        for (const TrackElement& b : point.track) {
          if (a.image_id < b.image_id &&
              Group(a.image_id) != Group(b.image_id)) {
            ++shared[{a.image_id, b.image_id}];
          }
        }
      }
    }
    return std::max_element(
               shared.begin(), shared.end(),
               [](const auto& x, const auto& y) { return x.second < y.second; })
        ->first;
  }

  int64_t Group(image_t id) const { return scene_->group_of_image.at(id); }

  // Feature pairs of every cross-group image pair sharing >= 15 landmarks.
  std::map<std::pair<image_t, image_t>, LinkFeaturePairs> CrossPairs(
      const Reconstruction& model) const {
    std::map<std::pair<image_t, image_t>, LinkFeaturePairs> pairs;
    for (const auto& [id, point] : model.points3D) {
      for (const TrackElement& a : point.track) {
        for (const TrackElement& b : point.track) {
          if (a.image_id < b.image_id &&
              Group(a.image_id) != Group(b.image_id)) {
            pairs[{a.image_id, b.image_id}].push_back(
                {a.point2D_idx, b.point2D_idx});
          }
        }
      }
    }
    for (auto it = pairs.begin(); it != pairs.end();) {
      it = it->second.size() < 15 ? pairs.erase(it) : std::next(it);
    }
    return pairs;
  }

  // Relative pose errors of CALIBRATED rows against the truth; checks the
  // matches of every row written by the linker.
  Errors CheckRows(const Database& db, bool expect_markers) const {
    Errors errors;
    int rows = 0;
    for (const auto& [pair_id, geometry] : db.ReadAllTwoViewGeometries()) {
      image_t id1, id2;
      PairIdToImagePair(pair_id, &id1, &id2);
      if (id2 == kLocalizationImage || (id1 == 1 && id2 == 2) ||
          (expect_markers && std::make_pair(id1, id2) == existing_)) {
        EXPECT_EQ(geometry.tvec, Marker(2).tvec) << id1 << "-" << id2;
        continue;
      }
      ++rows;
      EXPECT_NE(Group(id1), Group(id2)) << id1 << "-" << id2;
      const FeatureMatchesBlob matches = db.ReadMatches(id1, id2);
      EXPECT_GE(matches.rows(), LinkPairOptions().min_pair_matches);
      if (geometry.config != TwoViewGeometry::kCalibrated) {
        EXPECT_EQ(geometry.config, TwoViewGeometry::kDegenerate);
        EXPECT_EQ(geometry.matches.rows(), 0);
        continue;
      }
      ++errors.calibrated;
      EXPECT_LE(geometry.matches.rows(), matches.rows());
      int right = 0;
      for (Eigen::Index r = 0; r < geometry.matches.rows(); ++r) {
        const int64_t t1 = scene_->true_point.at(id1)[geometry.matches(r, 0)];
        const int64_t t2 = scene_->true_point.at(id2)[geometry.matches(r, 1)];
        right += t1 >= 0 && t1 == t2 ? 1 : 0;
      }
      EXPECT_GE(right, 0.98 * geometry.matches.rows());
      const Rigid3d truth = scene_->true_cam_from_world.at(id2) *
                            scene_->true_cam_from_world.at(id1).Inverse();
      const Eigen::Quaterniond q = FromQvec(geometry.qvec);
      errors.rotation_deg.push_back(
          RotationAngleDeg(q * truth.rotation.conjugate()));
      errors.direction_deg.push_back(
          AngleDeg(geometry.tvec, truth.translation));
      EXPECT_NEAR(geometry.tvec.norm(), 1.0, 1e-9);
      // E = [t]x R of the stored pose; F = K^-T E K^-1 (unit norm).
      const Eigen::Matrix3d E = Hat(geometry.tvec) * q.toRotationMatrix();
      EXPECT_LT((geometry.E - E).norm(), 1e-6 * E.norm());
      const Eigen::Matrix3d K_inv =
          scene_->camera.CalibrationMatrix().inverse();
      Eigen::Matrix3d F = K_inv.transpose() * E * K_inv;
      F /= F.norm();
      EXPECT_LT(std::min((geometry.F - F).norm(), (geometry.F + F).norm()),
                1e-6);
    }
    EXPECT_GT(rows, 10);
    return errors;
  }

  static std::unique_ptr<Scene> scene_;
  static std::unique_ptr<Reconstruction> linked_;
  std::string path_;
  std::pair<image_t, image_t> existing_;
};
std::unique_ptr<Scene> LinkPairsTest::scene_;
std::unique_ptr<Reconstruction> LinkPairsTest::linked_;

TEST_F(LinkPairsTest, WritesCrossGroupPairsWithTheTruePose) {
  MakeDatabase();
  LinkPairCounts counts;
  {
    Database db(path_);
    counts = WriteLinkPairs(*linked_, scene_->group_of_image, LinkPairOptions(),
                            &db);
  }
  std::cout << counts.ToJson().Dump(0) << "\n";
  EXPECT_EQ(counts.num_skipped_existing, 1);
  EXPECT_EQ(counts.num_written, counts.num_pairs - 1);
  EXPECT_EQ(counts.num_calibrated + counts.num_degenerate, counts.num_written);
  EXPECT_GE(counts.num_calibrated, 0.95 * counts.num_written);
  EXPECT_LT(counts.time_s, 2.0);

  const Database db(path_, OpenMode::kReadOnly);
  EXPECT_EQ(db.NumVerifiedPairs(), static_cast<size_t>(counts.num_written + 3));
  EXPECT_EQ(db.NumMatchedPairs(), static_cast<size_t>(counts.num_written + 3));
  const Errors errors = CheckRows(db, true);
  std::cout << "calibrated " << errors.calibrated << ": rotation error median "
            << errors.Median(errors.rotation_deg) << " max "
            << errors.Max(errors.rotation_deg)
            << " deg, translation direction median "
            << errors.Median(errors.direction_deg) << " max "
            << errors.Max(errors.direction_deg) << " deg\n";
  EXPECT_EQ(errors.calibrated, counts.num_calibrated);
  // Before a bundle adjustment: the offsets of the groups (0.2-0.5 deg)
  // and, for small overlaps, the conditioning of E on flat ground.
  EXPECT_LT(errors.Median(errors.rotation_deg), 0.3);
  EXPECT_LT(errors.Max(errors.rotation_deg), 2.0);
  EXPECT_LT(errors.Median(errors.direction_deg), 0.5);
  EXPECT_LT(errors.Max(errors.direction_deg), 2.0);
}

TEST_F(LinkPairsTest, OverwriteReplacesOnlyLinkRows) {
  MakeDatabase();
  Database db(path_);
  const LinkPairCounts first =
      WriteLinkPairs(*linked_, scene_->group_of_image, LinkPairOptions(), &db);
  LinkPairOptions overwrite;
  overwrite.overwrite_existing = true;
  const LinkPairCounts second =
      WriteLinkPairs(*linked_, scene_->group_of_image, overwrite, &db);
  EXPECT_EQ(second.num_replaced, first.num_pairs);
  EXPECT_EQ(second.num_written, first.num_pairs);
  EXPECT_EQ(second.num_skipped_existing, 0);
  EXPECT_EQ(db.NumVerifiedPairs(), static_cast<size_t>(first.num_pairs + 2));
  CheckRows(db, false);
  // Without overwrite everything is skipped now.
  const LinkPairCounts third =
      WriteLinkPairs(*linked_, scene_->group_of_image, LinkPairOptions(), &db);
  EXPECT_EQ(third.num_skipped_existing, first.num_pairs);
  EXPECT_EQ(third.num_written, 0);
}

// Before a bundle adjustment the poses of two groups disagree by their
// offsets: from the poses alone a third of the pairs are DEGENERATE and
// the rotation is off by the offset; refined, nearly all are CALIBRATED.
TEST_F(LinkPairsTest, RefinementFixesTheGroupOffsets) {
  Errors refined, unrefined;
  int pairs = 0;
  for (const auto& [key, matches] : CrossPairs(*linked_)) {
    const auto [id1, id2] = key;
    const Rigid3d truth = scene_->true_cam_from_world.at(id2) *
                          scene_->true_cam_from_world.at(id1).Inverse();
    for (const bool refine : {true, false}) {
      LinkPairOptions options;
      options.refine_relative_pose = refine;
      const TwoViewGeometry g = LinkPairGeometry(
          scene_->camera, linked_->images.at(id1), scene_->camera,
          linked_->images.at(id2), matches, options);
      if (g.config != TwoViewGeometry::kCalibrated) continue;
      Errors& e = refine ? refined : unrefined;
      ++e.calibrated;
      e.rotation_deg.push_back(
          RotationAngleDeg(FromQvec(g.qvec) * truth.rotation.conjugate()));
      e.direction_deg.push_back(AngleDeg(g.tvec, truth.translation));
    }
    ++pairs;
  }
  for (const Errors* e : {&unrefined, &refined}) {
    std::cout << (e == &refined ? "refined" : "from poses") << ": "
              << e->calibrated << "/" << pairs
              << " calibrated, rotation error median "
              << e->Median(e->rotation_deg) << " max "
              << e->Max(e->rotation_deg) << " deg, direction median "
              << e->Median(e->direction_deg) << " max "
              << e->Max(e->direction_deg) << " deg\n";
  }
  EXPECT_GE(refined.calibrated, 0.95 * pairs);
  EXPECT_LT(unrefined.calibrated, 0.8 * pairs);
  EXPECT_LT(refined.Median(refined.rotation_deg),
            0.7 * unrefined.Median(unrefined.rotation_deg));
}

// After a bundle adjustment (here: the true poses) the poses' geometry is
// kept, so the stored relative poses are exact.
TEST_F(LinkPairsTest, ConsistentPosesGiveTheirRelativePose) {
  Reconstruction corrected = *linked_;
  for (auto& [id, image] : corrected.images) {
    image.cam_from_world = scene_->true_cam_from_world.at(id);
  }
  int calibrated = 0, pairs = 0;
  double max_rotation = 0, max_direction = 0;
  for (const auto& [key, matches] : CrossPairs(corrected)) {
    const auto [id1, id2] = key;
    const Rigid3d truth = scene_->true_cam_from_world.at(id2) *
                          scene_->true_cam_from_world.at(id1).Inverse();
    const TwoViewGeometry g = LinkPairGeometry(
        scene_->camera, corrected.images.at(id1), scene_->camera,
        corrected.images.at(id2), matches, LinkPairOptions());
    ++pairs;
    if (g.config != TwoViewGeometry::kCalibrated) continue;
    ++calibrated;
    EXPECT_GE(g.matches.rows(), 0.95 * matches.size());
    max_rotation = std::max(
        max_rotation,
        RotationAngleDeg(FromQvec(g.qvec) * truth.rotation.conjugate()));
    max_direction =
        std::max(max_direction, AngleDeg(g.tvec, truth.translation));
  }
  std::cout << "true poses: " << calibrated << "/" << pairs
            << " calibrated, max rotation error " << max_rotation
            << " deg, max direction error " << max_direction << " deg\n";
  EXPECT_EQ(calibrated, pairs);
  EXPECT_LT(max_rotation, 1e-4);
  EXPECT_LT(max_direction, 1e-4);  // acos near 1 resolves ~1e-6 deg.
}

TEST_F(LinkPairsTest, BadInputWritesNothing) {
  MakeDatabase(/*with_sensor=*/false);
  {
    Database db(path_);
    EXPECT_THROW(WriteLinkPairs(*linked_, scene_->group_of_image,
                                LinkPairOptions(), &db),
                 Error);
    EXPECT_EQ(db.NumVerifiedPairs(), 3u);
  }
  path_ = CreateTestDir() + "/renamed.db";
  MakeDatabase();
  Reconstruction renamed = *linked_;
  renamed.images.at(existing_.first).name = "cam2/data/other.png";
  Reconstruction extra_keypoint = *linked_;
  extra_keypoint.images.at(existing_.first).points2D.emplace_back();
  Database db(path_);
  for (const Reconstruction* model : {&renamed, &extra_keypoint}) {
    EXPECT_THROW(
        WriteLinkPairs(*model, scene_->group_of_image, LinkPairOptions(), &db),
        Error);
  }
  auto groups = scene_->group_of_image;
  groups.erase(groups.begin());
  EXPECT_THROW(WriteLinkPairs(*linked_, groups, LinkPairOptions(), &db), Error);
  LinkPairOptions bad;
  bad.max_epipolar_error_px = 0;
  EXPECT_THROW(WriteLinkPairs(*linked_, scene_->group_of_image, bad, &db),
               Error);
  EXPECT_EQ(db.NumVerifiedPairs(), 3u);
  EXPECT_EQ(db.NumMatchedPairs(), 3u);
}

TEST_F(LinkPairsTest, ReadsFeaturesBack) {
  MakeDatabase();
  const Database db(path_, OpenMode::kReadOnly);
  std::vector<image_t> ids;
  for (const auto& [id, image] : scene_->model.images) ids.push_back(id);
  const auto features = ReadLinkFeatures(db, ids);
  ASSERT_EQ(features.size(), ids.size());
  for (image_t id : ids) {
    EXPECT_EQ(features.at(id).keypoints, scene_->features.at(id).keypoints);
    EXPECT_EQ(features.at(id).descriptors, scene_->features.at(id).descriptors);
  }
  // The localization image has keypoints but no descriptors.
  EXPECT_THROW(ReadLinkFeatures(db, {kLocalizationImage}), Error);
  EXPECT_THROW(ReadLinkFeatures(db, {4242}), Error);
}

}  // namespace
}  // namespace dcslam
