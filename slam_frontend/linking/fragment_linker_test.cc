#include "slam_frontend/linking/fragment_linker.h"

#include <gtest/gtest.h>

#include <iostream>
#include <memory>
#include <set>

#include "colmap_ext/util/check.h"
#include "slam_frontend/linking/link_test_scene.h"

namespace dcslam {
namespace {

using link_test::Evaluate;
using link_test::LinkQuality;
using link_test::MakeScene;
using link_test::Scene;
using link_test::SceneOptions;

void Print(const char* what, const FragmentLinkResult& result,
           const LinkQuality& q) {
  std::cout << what << ": merges " << q.merges << " (precision "
            << q.Precision() << "), true pairs " << q.true_pairs << " (recall "
            << q.Recall() << "), added observations " << q.added
            << " (precision " << q.AddedPrecision() << "), untracked "
            << q.untracked_correct << "/" << q.untracked_observations
            << " right, impostor links " << q.impostor_links << ", units "
            << result.num_units_validated << "/" << result.num_units_tried
            << ", " << result.time_total_s << " s\n";
}

// No landmark observed twice in one image.
void ExpectOneObservationPerImage(const Reconstruction& model) {
  for (const auto& [id, point] : model.points3D) {
    std::set<image_t> images;
    for (const TrackElement& el : point.track) {
      EXPECT_TRUE(images.insert(el.image_id).second)
          << "point " << id << " observed twice in image " << el.image_id;
    }
  }
}

void ExpectSameModel(const Reconstruction& a, const Reconstruction& b) {
  ASSERT_EQ(a.points3D.size(), b.points3D.size());
  for (const auto& [id, point] : a.points3D) {
    const auto it = b.points3D.find(id);
    ASSERT_NE(it, b.points3D.end()) << "point " << id;
    EXPECT_EQ(point.xyz, it->second.xyz);
    ASSERT_EQ(point.track.size(), it->second.track.size()) << "point " << id;
    for (size_t i = 0; i < point.track.size(); ++i) {
      EXPECT_EQ(point.track[i].image_id, it->second.track[i].image_id);
      EXPECT_EQ(point.track[i].point2D_idx, it->second.track[i].point2D_idx);
    }
  }
}

std::set<std::pair<int64_t, int64_t>> LinkedPairs(
    const FragmentLinkResult& result) {
  std::set<std::pair<int64_t, int64_t>> linked;
  for (const LinkGroupPair& pair : result.group_pairs) {
    if (pair.linked) linked.insert({pair.group1, pair.group2});
  }
  return linked;
}

// One scene and its default linking, shared by the tests.
class FragmentLinkerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = std::make_unique<Scene>(MakeScene());
    linked_ = std::make_unique<Reconstruction>(scene_->model);
    result_ = std::make_unique<FragmentLinkResult>(
        LinkFragments(scene_->group_of_image, scene_->features,
                      FragmentLinkerOptions(), linked_.get()));
  }
  static void TearDownTestSuite() {
    scene_.reset();
    linked_.reset();
    result_.reset();
  }
  static std::unique_ptr<Scene> scene_;
  static std::unique_ptr<Reconstruction> linked_;
  static std::unique_ptr<FragmentLinkResult> result_;
};
std::unique_ptr<Scene> FragmentLinkerTest::scene_;
std::unique_ptr<Reconstruction> FragmentLinkerTest::linked_;
std::unique_ptr<FragmentLinkResult> FragmentLinkerTest::result_;

TEST_F(FragmentLinkerTest, LinksOverlappingGroupsPrecisely) {
  const Scene& scene = *scene_;
  const Reconstruction& model = *linked_;
  const FragmentLinkResult& result = *result_;
  const LinkQuality q = Evaluate(scene, scene.model, model);
  Print("default", result, q);
  EXPECT_NO_THROW(model.Validate());
  ExpectOneObservationPerImage(model);
  EXPECT_GT(q.true_pairs, 800);
  EXPECT_GE(q.Precision(), 0.98);
  EXPECT_GE(q.Recall(), 0.7);
  EXPECT_GE(q.added, 2000);
  EXPECT_GE(q.AddedPrecision(), 0.98);
  EXPECT_EQ(result.num_merges, q.merges);
  EXPECT_EQ(result.num_points3D_after,
            result.num_points3D_before - result.num_merges);
  // The untracked image, 5 cm off, is registered by right observations.
  EXPECT_GE(q.untracked_correct, 300);
  EXPECT_GE(q.untracked_correct, 0.98 * q.untracked_observations);
  EXPECT_EQ(result.untracked_images,
            std::vector<image_t>{scene.untracked_image});
  EXPECT_EQ(result.registered_images,
            std::vector<image_t>{scene.untracked_image});
  // The impostor group lies over the others but shows other ground: its
  // units are tried and rejected, nothing links to it.
  EXPECT_EQ(q.impostor_links, 0);
  const auto linked = LinkedPairs(result);
  for (const auto& pair : linked) {
    EXPECT_NE(pair.first, link_test::kImpostorGroup);
    EXPECT_NE(pair.second, link_test::kImpostorGroup);
  }
  for (const auto& pair : std::set<std::pair<int64_t, int64_t>>{
           {0, 1}, {0, 2}, {1, 2}, {0, 4}, {2, 4}}) {
    EXPECT_TRUE(linked.count(pair)) << pair.first << "-" << pair.second;
  }
  bool impostor_tried = false;
  for (const LinkGroupPair& pair : result.group_pairs) {
    impostor_tried |= pair.group2 == link_test::kImpostorGroup ||
                      pair.group1 == link_test::kImpostorGroup;
  }
  EXPECT_TRUE(impostor_tried);
  EXPECT_LT(result.time_total_s, 3.0);
  const Json json = result.ToJson();
  EXPECT_EQ(json.at("num_merges").AsInt(), result.num_merges);
  EXPECT_EQ(json.at("group_pairs").size(), result.group_pairs.size());
}

TEST_F(FragmentLinkerTest, RerunChangesNothing) {
  const Scene& scene = *scene_;
  Reconstruction model = *linked_;
  const Reconstruction& once = *linked_;
  const FragmentLinkerOptions options;
  const FragmentLinkResult again =
      LinkFragments(scene.group_of_image, scene.features, options, &model);
  EXPECT_EQ(again.num_merges, 0);
  EXPECT_EQ(again.num_observations_added, 0);
  EXPECT_EQ(again.num_observations_dropped, 0);
  EXPECT_EQ(again.num_validated_matches, 0);
  EXPECT_NO_THROW(model.Validate());
  ExpectSameModel(once, model);
}

TEST_F(FragmentLinkerTest, Deterministic) {
  const Scene& scene = *scene_;
  Reconstruction model = scene.model;
  const FragmentLinkResult result = LinkFragments(
      scene.group_of_image, scene.features, FragmentLinkerOptions(), &model);
  ExpectSameModel(*linked_, model);
  EXPECT_EQ(result.num_validated_matches, result_->num_validated_matches);
  EXPECT_EQ(result.num_merge_votes, result_->num_merge_votes);
}

// A georeferenced world (UTM-sized coordinates) links the same.
TEST_F(FragmentLinkerTest, LargeWorldCoordinates) {
  const Scene& scene = *scene_;
  Reconstruction model = scene.model;
  model.Transform(Sim3d(1.0, Eigen::Quaterniond::Identity(),
                        Eigen::Vector3d(512345.5, 5123456.25, 310.0)));
  const FragmentLinkResult result = LinkFragments(
      scene.group_of_image, scene.features, FragmentLinkerOptions(), &model);
  const LinkQuality q = Evaluate(scene, scene.model, model);
  EXPECT_GE(q.Precision(), 0.98);
  EXPECT_NEAR(result.num_merges, result_->num_merges,
              0.01 * result_->num_merges);
  EXPECT_NEAR(result.num_observations_added, result_->num_observations_added,
              0.01 * result_->num_observations_added);
}

TEST_F(FragmentLinkerTest, OneGroupLinksNothing) {
  const Scene& scene = *scene_;
  std::map<image_t, int64_t> one_group;
  for (const auto& [id, group] : scene.group_of_image) one_group[id] = 7;
  Reconstruction model = scene.model;
  const FragmentLinkResult result =
      LinkFragments(one_group, scene.features, FragmentLinkerOptions(), &model);
  EXPECT_EQ(result.num_units_tried, 0);
  EXPECT_TRUE(result.group_pairs.empty());
  ExpectSameModel(scene.model, model);
}

// Without the pose check the same descriptors alias: the evaluation sees
// it (so the precision bounds above can fail).
TEST_F(FragmentLinkerTest, WithoutGeometryDescriptorsAlias) {
  const Scene& scene = *scene_;
  FragmentLinkerOptions options;
  options.max_reprojection_error_px = 1000;
  options.guided_search_radius_px = 0;
  options.max_pose_shift_m = 100;
  options.max_pose_rotation_deg = 180;
  Reconstruction model = scene.model;
  const FragmentLinkResult result =
      LinkFragments(scene.group_of_image, scene.features, options, &model);
  const LinkQuality q = Evaluate(scene, scene.model, model);
  Print("no geometry", result, q);
  EXPECT_LT(q.Precision(), 0.97);
  EXPECT_GT(q.impostor_links, 50);
  EXPECT_NO_THROW(model.Validate());
}

// Poses and points as a bundle adjustment would leave them (the truth).
void CorrectToTruth(const Scene& scene, Reconstruction* model) {
  for (auto& [id, image] : model->images) {
    image.cam_from_world = scene.true_cam_from_world.at(id);
  }
  for (auto& [id, point] : model->points3D) {
    point.xyz = scene.true_xyz.at(scene.true_point_of_landmark.at(id));
  }
}

// A bad clock-offset prior: offsets of 10-25 cm and 1-2.5 deg. The default
// radius finds almost nothing; the lead's second pass after a bundle
// adjustment (a small radius) then links, and so does a wide radius at once.
TEST(FragmentLinker, LargeOffsets) {
  SceneOptions scene_options;
  scene_options.offset_scale = 5;
  const Scene scene = MakeScene(scene_options);
  Reconstruction model = scene.model;
  const FragmentLinkResult first = LinkFragments(
      scene.group_of_image, scene.features, FragmentLinkerOptions(), &model);
  const LinkQuality first_q = Evaluate(scene, scene.model, model);
  Print("5x offsets, 100 px", first, first_q);
  EXPECT_LT(first_q.Recall(), 0.3);
  EXPECT_GE(first_q.Precision(), 0.98);

  CorrectToTruth(scene, &model);
  FragmentLinkerOptions small;
  small.search_radius_px = 15;
  const FragmentLinkResult second =
      LinkFragments(scene.group_of_image, scene.features, small, &model);
  const LinkQuality second_q = Evaluate(scene, scene.model, model);
  Print("then corrected, 15 px", second, second_q);
  EXPECT_GE(second_q.Precision(), 0.98);
  EXPECT_GE(second_q.Recall(), 0.7);
  EXPECT_GE(second_q.AddedPrecision(), 0.98);
  EXPECT_EQ(second_q.impostor_links, 0);
  EXPECT_NO_THROW(model.Validate());
  ExpectOneObservationPerImage(model);

  FragmentLinkerOptions wide;
  wide.search_radius_px = 250;
  Reconstruction at_once = scene.model;
  const FragmentLinkResult result =
      LinkFragments(scene.group_of_image, scene.features, wide, &at_once);
  const LinkQuality q = Evaluate(scene, scene.model, at_once);
  Print("5x offsets, 250 px", result, q);
  EXPECT_GE(q.Precision(), 0.98);
  EXPECT_GE(q.Recall(), 0.7);
  EXPECT_GE(q.AddedPrecision(), 0.98);
  EXPECT_EQ(q.impostor_links, 0);
  EXPECT_EQ(result.registered_images,
            std::vector<image_t>{scene.untracked_image});
  EXPECT_NO_THROW(at_once.Validate());
}

TEST_F(FragmentLinkerTest, BadInputThrowsAndLeavesTheModel) {
  const Scene& scene = *scene_;
  const FragmentLinkerOptions options;
  const image_t id = scene.model.images.begin()->first;
  Reconstruction model = scene.model;
  const auto expect_error = [&](const std::map<image_t, int64_t>& groups,
                                const std::map<image_t, LinkImageFeatures>& f,
                                const FragmentLinkerOptions& o,
                                const std::string& message) {
    try {
      LinkFragments(groups, f, o, &model);
      ADD_FAILURE() << "no error, expected '" << message << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos)
          << e.what();
    }
    ExpectSameModel(scene.model, model);
  };
  auto features = scene.features;
  features.erase(id);
  expect_error(scene.group_of_image, features, options, "features missing");
  features = scene.features;
  features.at(id).descriptors.conservativeResize(
      features.at(id).descriptors.rows() - 1, 32);
  expect_error(scene.group_of_image, features, options, "descriptors");
  features = scene.features;
  features.at(id).keypoints.conservativeResize(
      features.at(id).keypoints.rows() - 1, 4);
  expect_error(scene.group_of_image, features, options, "points2D but");
  features = scene.features;
  features.at(id).keypoints(3, 0) += 2.f;
  expect_error(scene.group_of_image, features, options, "disagree");
  features = scene.features;
  features.at(id).descriptors.conservativeResize(
      features.at(id).descriptors.rows(), 16);
  expect_error(scene.group_of_image, features, options, "expected 32");
  auto groups = scene.group_of_image;
  groups.erase(id);
  expect_error(groups, scene.features, options, "has no group");
  FragmentLinkerOptions bad = options;
  bad.lowe_ratio = 0;
  expect_error(scene.group_of_image, scene.features, bad, "lowe_ratio");
  bad = options;
  bad.min_pose_inliers = 3;
  expect_error(scene.group_of_image, scene.features, bad, "min_pose_inliers");
  EXPECT_THROW(
      LinkFragments(scene.group_of_image, scene.features, options, nullptr),
      Error);
}

}  // namespace
}  // namespace dcslam
