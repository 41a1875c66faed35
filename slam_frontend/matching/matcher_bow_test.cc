// Searches through the BoW direct index: reference-keyframe tracking, loop
// matching between keyframes, and triangulation pairs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "colmap_ext/util/check.h"
#include "slam_frontend/matching/matcher.h"
#include "slam_frontend/matching/matching_test_scene.h"

namespace dcslam {
namespace {

using namespace matching_test;  // NOLINT: test-only helpers.

MatcherOptions WithOrientation(bool check) {
  MatcherOptions options;
  options.check_orientation = check;
  return options;
}

TEST(BowSearch, FrameRecoversMatchesAndOrientationDropsRotatedOnes) {
  Scene scene(SceneOptions{});
  Map map;
  LandmarkTable table;
  const Rendered reference = scene.Render(PoseAt({0, 0, 0}, 0), 0);
  const auto keyframe = AddKeyframe(scene, &map, reference, &table);
  FinalizeLandmarks(table);

  // 60 keyframe points are hidden from the frame and planted elsewhere with
  // their descriptor but a wrong orientation: descriptor-perfect, wrong.
  std::set<int> hidden;
  std::vector<SceneFeature> planted;
  int k = 0;
  for (const auto& [p, i] : reference.feature_of_point) {
    if (k++ % 20 != 0 || hidden.size() >= 60) continue;
    hidden.insert(p);
    SceneFeature f;
    f.pt = Eigen::Vector2f(scene.Uniform(0, 640), scene.Uniform(0, 360));
    f.descriptor = scene.Observe(scene.points()[p].descriptor);
    f.octave = reference.frame.features->octave(i);
    f.angle_deg = WrapAngle(reference.frame.features->keypoints[i].angle_deg +
                            scene.Uniform(30, 330));
    planted.push_back(f);
  }
  Rendered current = scene.Render(PoseAt({0.1, 0, 0.2}, 3), 1, hidden, planted);

  for (const bool check : {false, true}) {
    current.frame.ResetMatches();
    const Matcher matcher(WithOrientation(check));
    const int n = matcher.SearchByBow(*keyframe, 0.7f, &current.frame);
    MatchStats stats;
    int planted_matched = 0;
    for (const auto& [p, landmark] : table.by_point) {
      stats.expected += current.feature_of_point.count(p) > 0;
    }
    for (size_t j = 0; j < current.truth.size(); ++j) {
      const auto& landmark = current.frame.landmarks[j];
      if (landmark == nullptr) continue;
      planted_matched += current.truth[j] == kPlanted;
      if (table.PointOf(landmark) == current.truth[j]) {
        ++stats.correct;
      } else {
        ++stats.wrong;
      }
    }
    std::printf(
        "bow frame (orientation %d): %d matches, expected %d, recall "
        "%.4f, wrong %.4f, planted matched %d of %zu\n",
        check, n, stats.expected, stats.Recall(), stats.WrongRate(),
        planted_matched, planted.size());
    EXPECT_EQ(n, stats.correct + stats.wrong);
    EXPECT_GT(stats.expected, 800);
    EXPECT_GT(stats.Recall(), 0.95);
    if (check) {
      EXPECT_EQ(planted_matched, 0);
      EXPECT_LT(stats.WrongRate(), 0.02);
    } else {
      EXPECT_GE(planted_matched, 54);  // Only the filter removes them.
    }
  }
}

TEST(BowSearch, FrameNeedsBowAndKeepsExistingMatches) {
  Scene scene(SceneOptions{});
  Map map;
  LandmarkTable table;
  const Rendered reference = scene.Render(PoseAt({0, 0, 0}, 0), 0);
  const auto keyframe = AddKeyframe(scene, &map, reference, &table);
  FinalizeLandmarks(table);
  Rendered current = scene.Render(PoseAt({0.1, 0, 0.1}, 2), 1);
  const Matcher matcher{MatcherOptions()};
  // A slot holding a landmark stays, and that landmark is not used again.
  const auto& [p0, j0] = *current.feature_of_point.begin();
  const auto other = table.by_point.rbegin()->second;
  current.frame.landmarks[j0] = other;
  EXPECT_GT(matcher.SearchByBow(*keyframe, 0.7f, &current.frame), 800);
  EXPECT_EQ(current.frame.landmarks[j0], other);
  int uses = 0;
  for (const auto& landmark : current.frame.landmarks)
    uses += landmark == other;
  EXPECT_EQ(uses, 1);

  current.frame.features->has_bow = false;
  EXPECT_THROW(matcher.SearchByBow(*keyframe, 0.7f, &current.frame), Error);
  current.frame.features->has_bow = true;
  EXPECT_THROW(matcher.SearchByBow(*keyframe, 0.f, &current.frame), Error);
  EXPECT_THROW(matcher.SearchByBow(*keyframe, 0.7f, nullptr), Error);
}

TEST(BowSearch, KeyframesMatchEachOthersLandmarks) {
  // Two sessions over the same place: separate landmarks, as at a loop.
  Scene scene(SceneOptions{});
  Map map;
  LandmarkTable table_a, table_b;
  const Rendered ra = scene.Render(PoseAt({0, 0, 0}, 0), 0);
  const Rendered rb = scene.Render(PoseAt({0.3, 0.05, 0.2}, 6), 1);
  const auto a = AddKeyframe(scene, &map, ra, &table_a);
  // b only has landmarks for 80% of its points.
  const auto b =
      AddKeyframe(scene, &map, rb, &table_b, [](int p) { return p % 5 != 0; });
  FinalizeLandmarks(table_a);
  FinalizeLandmarks(table_b);
  std::vector<std::shared_ptr<Landmark>> matches;
  const Matcher matcher{MatcherOptions()};
  const int n = matcher.SearchByBow(*a, *b, 0.75f, &matches);
  ASSERT_EQ(matches.size(), a->size());
  MatchStats stats;
  std::set<const Landmark*> used;
  for (const auto& [p, i] : ra.feature_of_point) {
    stats.expected += table_b.by_point.count(p) > 0;
  }
  for (size_t i = 0; i < matches.size(); ++i) {
    if (matches[i] == nullptr) continue;
    EXPECT_NE(a->landmark(i), nullptr);
    EXPECT_TRUE(used.insert(matches[i].get()).second);
    if (table_b.PointOf(matches[i]) == ra.truth[i]) {
      ++stats.correct;
    } else {
      ++stats.wrong;
    }
  }
  std::printf(
      "bow keyframes: %d matches, expected %d, recall %.4f, wrong "
      "%.4f\n",
      n, stats.expected, stats.Recall(), stats.WrongRate());
  EXPECT_EQ(n, stats.correct + stats.wrong);
  EXPECT_GT(stats.expected, 800);
  EXPECT_GT(stats.Recall(), 0.95);
  EXPECT_LT(stats.WrongRate(), 0.02);
  EXPECT_THROW(matcher.SearchByBow(*a, *b, 0.75f, nullptr), Error);
}

// Squared pixel distance from x2 to the image in kf2 of kf1's ray through
// x1 (two points of the ray, both in front of kf2).
double EpipolarDistance2(const SlamCamera& camera, const Keyframe& kf1,
                         const Keyframe& kf2, const Eigen::Vector2f& x1,
                         const Eigen::Vector2f& x2) {
  const Rigid3d world_from_cam1 = kf1.cam_from_world.Inverse();
  const auto image_at = [&](double depth) -> Eigen::Vector2d {
    const Eigen::Vector3d world =
        world_from_cam1 * camera.Unproject(x1.cast<double>(), depth);
    return camera.Project(kf2.cam_from_world * world);
  };
  const Eigen::Vector2d p = image_at(1.5), q = image_at(60.0);
  const Eigen::Vector2d dir = (q - p).normalized();
  const Eigen::Vector2d d = x2.cast<double>() - p;
  const double cross = d.x() * dir.y() - d.y() * dir.x();
  return cross * cross;
}

TEST(TriangulationSearch, ReturnsOnlyEpipolarConsistentPairs) {
  Scene scene(SceneOptions{});
  Map map;
  LandmarkTable table;
  // Even points are mapped already; odd ones wait for triangulation.
  const auto mapped = [](int p) { return p % 2 == 0; };
  const Rigid3d pose1 = PoseAt({0, 0, 0}, 0);
  const Rigid3d pose2 = PoseAt({0.4, 0.05, 0.3}, -4);
  const Rendered r1 = scene.Render(pose1, 0);
  const auto kf1 = AddKeyframe(scene, &map, r1, &table, mapped);
  const SlamCamera& camera = *scene.camera();

  // 40 unmapped points hidden in kf2 and planted 25 px off their epipolar
  // line, with a matching descriptor.
  std::set<int> hidden;
  std::vector<SceneFeature> planted;
  for (const auto& [p, i] : r1.feature_of_point) {
    if (mapped(p) || hidden.size() >= 40 || p % 7 != 1) continue;
    const Eigen::Vector3d point_cam2 = pose2 * scene.points()[p].position;
    const int level = scene.LevelFrom(p, pose2.Inverse().translation);
    if (point_cam2.z() < 0.5 || level < 0) continue;
    const Eigen::Vector2d uv = camera.Project(point_cam2);
    // Perpendicular to the epipolar direction (towards the other depth).
    const Eigen::Vector2d far = camera.Project(
        pose2 *
        (pose1.Inverse() *
         camera.Unproject(r1.frame.features->points[i].cast<double>(), 60.0)));
    const Eigen::Vector2d along = (far - uv).normalized();
    const Eigen::Vector2d off =
        uv + 25.0 * Eigen::Vector2d(-along.y(), along.x());
    if (!camera.IsInImage(off.x(), off.y())) continue;
    hidden.insert(p);
    SceneFeature f;
    f.pt = off.cast<float>();
    f.descriptor = scene.Observe(scene.points()[p].descriptor);
    f.octave = level;
    f.angle_deg = r1.frame.features->keypoints[i].angle_deg;
    // It would pass on descriptors alone.
    EXPECT_LE(HammingDistance(f.descriptor, r1.frame.features->descriptors[i]),
              MatcherOptions().th_low);
    planted.push_back(f);
  }
  ASSERT_GE(planted.size(), 30u);
  const Rendered r2 = scene.Render(pose2, 1, hidden, planted);
  const auto kf2 = AddKeyframe(scene, &map, r2, &table, mapped);
  FinalizeLandmarks(table);

  const Matcher matcher{MatcherOptions()};
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  const int n = matcher.SearchForTriangulation(*kf1, *kf2, &pairs);
  ASSERT_EQ(n, static_cast<int>(pairs.size()));
  MatchStats stats;
  for (const auto& [p, i] : r1.feature_of_point) {
    stats.expected += !mapped(p) && r2.feature_of_point.count(p) > 0;
  }
  std::set<uint32_t> used2;
  int planted_returned = 0;
  double max_ratio = 0.0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    if (k > 0) {
      EXPECT_LT(pairs[k - 1].first, i);
    }
    EXPECT_TRUE(used2.insert(j).second);
    EXPECT_EQ(kf1->landmark(i), nullptr);
    EXPECT_EQ(kf2->landmark(j), nullptr);
    const double scale2 = camera.scales[kf2->features().octave(j)];
    const double ratio =
        EpipolarDistance2(camera, *kf1, *kf2, kf1->features().points[i],
                          kf2->features().points[j]) /
        (3.84 * scale2 * scale2);
    max_ratio = std::max(max_ratio, ratio);
    planted_returned += r2.truth[j] == kPlanted;
    if (r1.truth[i] >= 0 && r1.truth[i] == r2.truth[j]) {
      ++stats.correct;
    } else {
      ++stats.wrong;
    }
  }
  std::printf(
      "triangulation: %d pairs, expected %d, recall %.4f, wrong %.4f, "
      "max epipolar chi2 / 3.84 = %.3f\n",
      n, stats.expected, stats.Recall(), stats.WrongRate(), max_ratio);
  EXPECT_LT(max_ratio, 1.0 + 1e-6);
  EXPECT_EQ(planted_returned, 0);
  EXPECT_GT(stats.expected, 400);
  EXPECT_GT(stats.Recall(), 0.9);
  EXPECT_LT(stats.WrongRate(), 0.02);
}

TEST(TriangulationSearch, NeedsBowVectors) {
  Scene scene(SceneOptions{});
  Map map;
  LandmarkTable table;
  Rendered r1 = scene.Render(PoseAt({0, 0, 0}, 0), 0);
  r1.frame.features->has_bow = false;
  const auto kf1 = AddKeyframe(scene, &map, r1, &table);
  const auto kf2 =
      AddKeyframe(scene, &map, scene.Render(PoseAt({0.2, 0, 0}, 0), 1), &table);
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  const Matcher matcher{MatcherOptions()};
  EXPECT_THROW(matcher.SearchForTriangulation(*kf1, *kf2, &pairs), Error);
  EXPECT_THROW(matcher.SearchForTriangulation(*kf2, *kf2, nullptr), Error);
}

}  // namespace
}  // namespace dcslam
