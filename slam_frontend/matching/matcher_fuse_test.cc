// Landmark fusion (local mapping and loop correction) and the loop
// projection search with an explicit pose.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "colmap_ext/util/check.h"
#include "slam_frontend/matching/matcher.h"
#include "slam_frontend/matching/matching_test_scene.h"

namespace dcslam {
namespace {

using namespace matching_test;  // NOLINT: test-only helpers.

// Keyframes A and C share landmarks `la`. Keyframe B (and D, E near it) see
// the same place; per point p visible in B and mapped by A/C:
//   p % 3 == 0: B holds a duplicate landmark from `lb` (p % 6 == 0: D and E
//               hold it too, so it has more observations),
//   p % 3 == 1: B's feature has no landmark,
//   p % 3 == 2: B already holds the `la` landmark.
struct FuseScene {
  FuseScene() : scene(SceneOptions{}) {
    ra = scene.Render(PoseAt({0, 0, 0}, 0), 0);
    rc = scene.Render(PoseAt({0.1, 0, 0.05}, 1), 1);
    a = AddKeyframe(scene, &map, ra, &la);
    c = AddKeyframe(scene, &map, rc, &la);
    b_pose = PoseAt({0.3, 0.02, 0.3}, -3);
    rb = scene.Render(b_pose, 2);
    rd = scene.Render(PoseAt({0.35, 0, 0.35}, -2), 3);
    re = scene.Render(PoseAt({0.4, 0, 0.3}, -4), 4);
    b = map.AddKeyframe(rb.frame, 0);
    d = map.AddKeyframe(rd.frame, 0);
    e = map.AddKeyframe(re.frame, 0);
    const auto mapped = [this](int p) { return la.by_point.count(p) > 0; };
    AssociatePoints(scene, &map, b.get(), rb, &la,
                    [&](int p) { return mapped(p) && p % 3 == 2; });
    const Eigen::Vector3d offset(0.01, -0.005, 0.01);
    AssociatePoints(
        scene, &map, b.get(), rb, &lb,
        [&](int p) { return mapped(p) && p % 3 == 0; }, offset);
    for (const auto& [kf, rendered] :
         {std::pair{d.get(), &rd}, std::pair{e.get(), &re}}) {
      AssociatePoints(scene, &map, kf, *rendered, &lb, [&](int p) {
        return lb.by_point.count(p) > 0 && p % 6 == 0;
      });
    }
    FinalizeLandmarks(la);
    FinalizeLandmarks(lb);
    for (const auto& [p, landmark] : la.by_point) {
      candidates.push_back(landmark);
    }
  }

  int PointOf(const std::shared_ptr<Landmark>& landmark) const {
    const int p = la.PointOf(landmark);
    return p >= 0 ? p : lb.PointOf(landmark);
  }
  // Points of B's features, by kind.
  std::vector<int> PointsInB(int kind) const {
    std::vector<int> points;
    for (const auto& [p, j] : rb.feature_of_point) {
      if (la.by_point.count(p) > 0 && p % 3 == kind) points.push_back(p);
    }
    return points;
  }
  // Every observation is mirrored by its keyframe's slot.
  void ExpectConsistent() const {
    for (const auto& landmark : map.Landmarks()) {
      ASSERT_FALSE(landmark->bad);
      for (const auto& [kf_id, obs] : landmark->observations()) {
        EXPECT_EQ(obs.keyframe->landmark(obs.feature), landmark);
      }
    }
  }

  Scene scene;
  Map map;
  LandmarkTable la, lb;
  Rendered ra, rb, rc, rd, re;
  Rigid3d b_pose;
  std::shared_ptr<Keyframe> a, b, c, d, e;
  std::vector<std::shared_ptr<Landmark>> candidates;
};

TEST(Fuse, MergesDuplicatesAndAssociatesFreeFeatures) {
  FuseScene s;
  const std::vector<int> duplicated = s.PointsInB(0);
  const std::vector<int> free_points = s.PointsInB(1);
  const std::vector<int> present = s.PointsInB(2);
  ASSERT_GT(duplicated.size(), 200u);
  // Expected survivors, and the union of each pair's observations.
  std::map<int, std::shared_ptr<Landmark>> survivor;
  std::map<int, std::map<uint64_t, uint32_t>> union_obs;
  for (const int p : duplicated) {
    const auto& old_a = s.la.by_point.at(p);
    const auto& old_b = s.lb.by_point.at(p);
    survivor[p] =
        old_b->num_observations() > old_a->num_observations() ? old_b : old_a;
    for (const auto& lm : {old_a, old_b}) {
      for (const auto& [id, obs] : lm->observations()) {
        union_obs[p][id] = obs.feature;
      }
    }
  }
  const size_t landmarks_before = s.map.NumLandmarks();

  const Matcher matcher{MatcherOptions()};
  const int fused = matcher.Fuse(&s.map, s.b.get(), s.candidates, 3.f);

  int merged = 0, lb_survived = 0;
  for (const int p : duplicated) {
    const auto& lm = survivor[p];
    if (lm->bad) continue;
    std::map<uint64_t, uint32_t> obs;
    for (const auto& [id, o] : lm->observations()) obs[id] = o.feature;
    if (obs != union_obs[p]) continue;
    const auto& other =
        lm == s.la.by_point.at(p) ? s.lb.by_point.at(p) : s.la.by_point.at(p);
    EXPECT_TRUE(other->bad);
    EXPECT_EQ(other->replaced_by, lm);
    ++merged;
    lb_survived += lm == s.lb.by_point.at(p);
  }
  int associated = 0;
  for (const int p : free_points) {
    const uint32_t j = s.rb.feature_of_point.at(p);
    associated +=
        s.b->landmark(j) == s.la.by_point.at(p) &&
        s.la.by_point.at(p)->FeatureIn(s.b.get()) == static_cast<int>(j);
  }
  for (const int p : present) {
    EXPECT_EQ(s.b->landmark(s.rb.feature_of_point.at(p)), s.la.by_point.at(p));
  }
  MatchStats slots;
  for (size_t j = 0; j < s.b->size(); ++j) {
    if (s.b->landmark(j) == nullptr) continue;
    if (s.PointOf(s.b->landmark(j)) == s.rb.truth[j]) {
      ++slots.correct;
    } else {
      ++slots.wrong;
    }
  }
  std::printf(
      "fuse: %d fused; merged %d of %zu duplicates (%d kept the B "
      "landmark), associated %d of %zu free features, wrong slots "
      "%.4f\n",
      fused, merged, duplicated.size(), lb_survived, associated,
      free_points.size(), slots.WrongRate());
  EXPECT_GT(merged, 0.95 * duplicated.size());
  EXPECT_GT(lb_survived, 20);
  EXPECT_GT(associated, 0.95 * free_points.size());
  EXPECT_LT(slots.WrongRate(), 0.02);
  EXPECT_GE(fused, merged + associated);
  EXPECT_LE(fused, merged + associated + 0.02 * (merged + associated));
  EXPECT_EQ(s.map.NumLandmarks() + merged, landmarks_before);
  s.ExpectConsistent();
  // Everything is fused: a second pass finds nothing new.
  EXPECT_LT(matcher.Fuse(&s.map, s.b.get(), s.candidates, 3.f), 0.02 * fused);
  EXPECT_THROW(matcher.Fuse(nullptr, s.b.get(), s.candidates, 3.f), Error);
  EXPECT_THROW(matcher.Fuse(&s.map, s.b.get(), s.candidates, 0.f), Error);
}

TEST(Fuse, ReprojectionGateRejectsOffsetFeatures) {
  // A landmark 4 px (level 0, sigma 1) from the only candidate feature: in
  // the radius, but chi2 = 16 > 5.99.
  auto camera = MakeCamera();
  Map map;
  SceneFeature f;
  f.pt = {324.f, 180.f};
  f.descriptor = {9, 9, 9, 9};
  Rendered r = BuildFrame(camera, {f}, Rigid3d(), 0);
  const auto keyframe = map.AddKeyframe(r.frame, 0);
  auto landmark = map.AddLandmark({0, 0, 4}, nullptr);
  landmark->descriptor = f.descriptor;
  landmark->normal = {0, 0, 1};
  landmark->max_distance = 4.0;  // Predicted level 0.
  landmark->min_distance = 1.0;
  const Matcher matcher{MatcherOptions()};
  EXPECT_EQ(matcher.Fuse(&map, keyframe.get(), {landmark}, 5.f), 0);
  landmark->position = {0.015, 0, 4};  // 2.5 px: chi2 6.25, still out.
  EXPECT_EQ(matcher.Fuse(&map, keyframe.get(), {landmark}, 5.f), 0);
  landmark->position = {0.017, 0, 4};  // 2.3 px: chi2 5.29, in.
  EXPECT_EQ(matcher.Fuse(&map, keyframe.get(), {landmark}, 5.f), 1);
  EXPECT_EQ(keyframe->landmark(0), landmark);
}

TEST(FuseWithPose, ReportsReplacementsAndAssociatesWithTheGivenPose) {
  FuseScene s;
  // B's stored pose has drifted by 0.5 m; the loop-corrected pose is given.
  s.b->cam_from_world =
      Rigid3d(Eigen::Quaterniond::Identity(), {0.5, 0, 0}) * s.b_pose;
  const std::vector<int> duplicated = s.PointsInB(0);
  const std::vector<int> free_points = s.PointsInB(1);
  const size_t landmarks_before = s.map.NumLandmarks();
  const Matcher matcher{MatcherOptions()};
  std::vector<std::pair<std::shared_ptr<Landmark>, std::shared_ptr<Landmark>>>
      replace;
  const int count = matcher.FuseWithPose(&s.map, s.b.get(), s.b_pose,
                                         s.candidates, 4.f, &replace);
  int right_pairs = 0, wrong_pairs = 0;
  for (const auto& [existing, candidate] : replace) {
    EXPECT_FALSE(existing->bad);  // Reported, not replaced.
    const int p = s.PointOf(existing);
    if (p >= 0 && p % 3 == 0 && existing == s.lb.by_point.at(p) &&
        candidate == s.la.by_point.at(p)) {
      ++right_pairs;
    } else {
      ++wrong_pairs;
    }
  }
  int associated = 0;
  for (const int p : free_points) {
    associated +=
        s.b->landmark(s.rb.feature_of_point.at(p)) == s.la.by_point.at(p);
  }
  std::printf(
      "fuse with pose: %d; replace pairs %d right of %zu duplicates, "
      "%d wrong; associated %d of %zu\n",
      count, right_pairs, duplicated.size(), wrong_pairs, associated,
      free_points.size());
  EXPECT_GT(right_pairs, 0.95 * duplicated.size());
  EXPECT_LT(wrong_pairs, 0.02 * right_pairs);
  EXPECT_GT(associated, 0.95 * free_points.size());
  // The rest are associations to features of other points.
  const int others = count - static_cast<int>(replace.size()) - associated;
  EXPECT_GE(others, 0);
  EXPECT_LT(others, 0.02 * count);
  EXPECT_EQ(s.map.NumLandmarks(), landmarks_before);
  s.ExpectConsistent();
  // Applying the pairs as loop closing does merges them.
  for (const auto& [existing, candidate] : replace) {
    s.map.ReplaceLandmark(existing, candidate);
  }
  EXPECT_EQ(s.map.NumLandmarks() + right_pairs + wrong_pairs, landmarks_before);
  s.ExpectConsistent();
  EXPECT_THROW(matcher.FuseWithPose(&s.map, s.b.get(), s.b_pose, s.candidates,
                                    4.f, nullptr),
               Error);
}

TEST(LoopProjectionSearch, FillsMatchesWithTheGivenPose) {
  FuseScene s;
  s.b->cam_from_world =
      Rigid3d(Eigen::Quaterniond::Identity(), {0, -0.4, 0.2}) * s.b_pose;
  // The first 100 correct matches are known (e.g. from the Sim3 search).
  std::vector<std::shared_ptr<Landmark>> matches(s.b->size());
  std::map<uint32_t, std::shared_ptr<Landmark>> known;
  MatchStats stats;
  for (const auto& [p, j] : s.rb.feature_of_point) {
    if (s.la.by_point.count(p) == 0) continue;
    if (known.size() < 100) {
      known[j] = s.la.by_point.at(p);
      matches[j] = known[j];
    } else {
      ++stats.expected;
    }
  }
  const Matcher matcher{MatcherOptions()};
  const int n =
      matcher.SearchByProjection(*s.b, s.b_pose, s.candidates, 10.f, &matches);
  std::set<const Landmark*> seen;
  for (size_t j = 0; j < matches.size(); ++j) {
    if (matches[j] == nullptr) continue;
    EXPECT_TRUE(seen.insert(matches[j].get()).second);
    if (known.count(j) > 0) {
      EXPECT_EQ(matches[j], known[j]);
    } else if (s.PointOf(matches[j]) == s.rb.truth[j]) {
      ++stats.correct;
    } else {
      ++stats.wrong;
    }
  }
  std::printf("loop projection: %d new, expected %d, recall %.4f, wrong %.4f\n",
              n, stats.expected, stats.Recall(), stats.WrongRate());
  EXPECT_EQ(n, stats.correct + stats.wrong);
  EXPECT_GT(stats.Recall(), 0.95);
  EXPECT_LT(stats.WrongRate(), 0.02);

  std::vector<std::shared_ptr<Landmark>> sized;  // Empty: sized here.
  EXPECT_GT(
      matcher.SearchByProjection(*s.b, s.b_pose, s.candidates, 10.f, &sized),
      n);
  EXPECT_EQ(sized.size(), s.b->size());
  std::vector<std::shared_ptr<Landmark>> wrong_size(3);
  EXPECT_THROW(matcher.SearchByProjection(*s.b, s.b_pose, s.candidates, 10.f,
                                          &wrong_size),
               Error);
}

}  // namespace
}  // namespace dcslam
