// ProjectLandmark and the two projection searches into a tracked frame.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

#include "colmap_ext/util/check.h"
#include "slam_frontend/matching/matcher.h"
#include "slam_frontend/matching/matching_test_scene.h"

namespace dcslam {
namespace {

using namespace matching_test;  // NOLINT: test-only helpers.

std::shared_ptr<Landmark> MakeLandmark(Map* map, const Eigen::Vector3d& xyz,
                                       const Eigen::Vector3d& normal) {
  auto landmark = map->AddLandmark(xyz, nullptr);
  landmark->normal = normal;
  landmark->min_distance = 1.0;
  landmark->max_distance = 10.0;
  return landmark;
}

TEST(ProjectLandmark, PredictsPixelStereoLevelAndAngle) {
  const auto camera = MakeCamera();
  Map map;
  const auto landmark = MakeLandmark(&map, {0.5, -0.25, 5.0}, {0, 0, 1});
  ProjectedLandmark projected;
  ASSERT_TRUE(ProjectLandmark(*camera, Rigid3d(), landmark, 0.5, &projected));
  EXPECT_EQ(projected.landmark, landmark);
  EXPECT_NEAR(projected.uv.x(), 320.0 + 400.0 * 0.1, 1e-9);
  EXPECT_NEAR(projected.uv.y(), 180.0 - 400.0 * 0.05, 1e-9);
  EXPECT_NEAR(projected.u_right, projected.uv.x() - 400.0 * kBaseline / 5.0,
              1e-9);
  const double distance = landmark->position.norm();
  EXPECT_NEAR(projected.view_cos, 5.0 / distance, 1e-9);
  EXPECT_EQ(projected.predicted_level, camera->PredictLevel(distance, 10.0));
  EXPECT_EQ(projected.predicted_level, 4);  // ceil(log(10 / 5.03) / log 1.2).

  // The mean of unit rays is shorter than 1; the cosine must not shrink.
  landmark->normal = {0, 0, 0.5};
  ASSERT_TRUE(ProjectLandmark(*camera, Rigid3d(), landmark, 0.5, &projected));
  EXPECT_NEAR(projected.view_cos, 5.0 / distance, 1e-9);

  // A mono camera predicts no right image coordinate.
  auto mono = MakeCamera();
  mono->pinhole.baseline_m = 0.0;
  ASSERT_TRUE(ProjectLandmark(*mono, Rigid3d(), landmark, 0.5, &projected));
  EXPECT_EQ(projected.u_right, -1.0);
}

TEST(ProjectLandmark, RejectsInvisibleCases) {
  const auto camera = MakeCamera();
  Map map;
  ProjectedLandmark projected;
  const auto accept = [&](const Eigen::Vector3d& xyz,
                          const Eigen::Vector3d& normal,
                          double min_view_cos = 0.5,
                          const Rigid3d& cam_from_world = Rigid3d()) {
    return ProjectLandmark(*camera, cam_from_world,
                           MakeLandmark(&map, xyz, normal), min_view_cos,
                           &projected);
  };
  const Eigen::Vector3d z(0, 0, 1);
  EXPECT_TRUE(accept({0, 0, 5}, z));
  EXPECT_FALSE(accept({0, 0, -5}, -z));   // Behind.
  EXPECT_FALSE(accept({5, 0, 5}, z));     // u = 720 > 640.
  EXPECT_FALSE(accept({0, -3, 5}, z));    // v = -60.
  EXPECT_TRUE(accept({0, 0, 11.9}, z));   // <= 1.2 * max.
  EXPECT_FALSE(accept({0, 0, 12.1}, z));  // Too far.
  EXPECT_TRUE(accept({0, 0, 0.85}, z));   // >= 0.8 * min.
  EXPECT_FALSE(accept({0, 0, 0.75}, z));  // Too close.
  const double to_rad = M_PI / 180.0;
  const Eigen::Vector3d at50(std::sin(50 * to_rad), 0, std::cos(50 * to_rad));
  const Eigen::Vector3d at70(std::sin(70 * to_rad), 0, std::cos(70 * to_rad));
  EXPECT_TRUE(accept({0, 0, 5}, at50));
  EXPECT_FALSE(accept({0, 0, 5}, at70));       // cos 70 = 0.34 < 0.5.
  EXPECT_FALSE(accept({0, 0, 5}, at50, 0.7));  // Stricter limit.
  EXPECT_FALSE(accept({0, 0, 5}, Eigen::Vector3d::Zero()));  // No normal yet.
  // The pose is applied: 10 m back puts the point beyond 1.2 * max.
  EXPECT_FALSE(accept({0, 0, 5}, z, 0.5,
                      Rigid3d(Eigen::Quaterniond::Identity(), {0, 0, 10})));
  auto bad = MakeLandmark(&map, {0, 0, 5}, z);
  bad->bad = true;
  EXPECT_FALSE(ProjectLandmark(*camera, Rigid3d(), bad, 0.5, &projected));
  EXPECT_FALSE(ProjectLandmark(*camera, Rigid3d(), nullptr, 0.5, &projected));
  EXPECT_THROW(ProjectLandmark(*camera, Rigid3d(), bad, 0.5, nullptr), Error);
}

// A map of two keyframes over a scene, and the first one as "last frame".
struct TrackingScene {
  explicit TrackingScene(const SceneOptions& options) : scene(options) {
    Rendered first = scene.Render(PoseAt({0, 0, 0}, 0), 0);
    keyframe = AddKeyframe(scene, &map, first, &table);
    AddKeyframe(scene, &map, scene.Render(PoseAt({0.12, 0, -0.1}, -2), 1),
                &table);
    FinalizeLandmarks(table);
    last = first.frame;
    last.landmarks = keyframe->landmarks();
  }

  // Scores the frame's matches against the truth of the rendering.
  MatchStats Score(const Rendered& current,
                   const std::set<int>& expected_points) const {
    MatchStats stats;
    for (const int p : expected_points) {
      if (current.feature_of_point.count(p) > 0) ++stats.expected;
    }
    for (size_t j = 0; j < current.truth.size(); ++j) {
      const auto& landmark = current.frame.landmarks[j];
      if (landmark == nullptr) continue;
      if (table.PointOf(landmark) == current.truth[j]) {
        ++stats.correct;
      } else {
        ++stats.wrong;
      }
    }
    return stats;
  }

  Scene scene;
  Map map;
  LandmarkTable table;
  std::shared_ptr<Keyframe> keyframe;
  SlamFrame last;
};

std::set<int> PointsOf(const TrackingScene& s,
                       const std::vector<std::shared_ptr<Landmark>>& slots) {
  std::set<int> points;
  for (const auto& landmark : slots) {
    if (landmark != nullptr) points.insert(s.table.PointOf(landmark));
  }
  return points;
}

// The prediction is off by ~1 cm and ~0.3 deg, like a constant-velocity
// guess.
Rigid3d Perturb(const Rigid3d& cam_from_world) {
  const Eigen::Quaterniond delta(Eigen::AngleAxisd(
      0.3 * M_PI / 180.0, Eigen::Vector3d(1, 2, 0.5).normalized()));
  return Rigid3d(delta, Eigen::Vector3d(0.006, -0.004, 0.008)) * cam_from_world;
}

TEST(MotionModelSearch, RecoversTrueMatchesForAnyMotion) {
  struct Motion {
    const char* name;
    Eigen::Vector3d center;
    double yaw_deg;
  };
  const std::vector<Motion> motions = {{"small", {0.02, 0.01, 0.03}, 1.0},
                                       {"forward", {0.03, 0, 0.30}, -1.5},
                                       {"backward", {-0.02, 0, -0.30}, 1.0}};
  uint64_t seed = 11;
  for (const Motion& motion : motions) {
    SceneOptions options;
    options.seed = seed++;
    TrackingScene s(options);
    const Rigid3d truth = PoseAt(motion.center, motion.yaw_deg);
    Rendered current = s.scene.Render(truth, 2);
    current.frame.cam_from_world = Perturb(truth);
    const Matcher matcher{MatcherOptions()};
    const int n = matcher.SearchByProjection(s.last, 7.f, &current.frame);
    const MatchStats stats = s.Score(current, PointsOf(s, s.last.landmarks));
    std::printf(
        "motion %-8s: %d matches, expected %d, recall %.4f, wrong %.4f\n",
        motion.name, n, stats.expected, stats.Recall(), stats.WrongRate());
    EXPECT_EQ(n, stats.correct + stats.wrong) << motion.name;
    EXPECT_GT(stats.expected, 800) << motion.name;
    EXPECT_GT(stats.Recall(), 0.95) << motion.name;
    EXPECT_LT(stats.WrongRate(), 0.02) << motion.name;
  }
}

TEST(MotionModelSearch, KeepsExistingMatchesAndReplacesTemporaries) {
  TrackingScene s(SceneOptions{});
  const Rigid3d truth = PoseAt({0.02, 0, 0.03}, 1.0);
  Rendered current = s.scene.Render(truth, 2);
  current.frame.cam_from_world = Perturb(truth);
  // Wrong but established landmarks on 30 features, temporary ones on 30.
  std::map<uint32_t, std::shared_ptr<Landmark>> kept;
  std::set<uint32_t> temporary;
  int wrong_point = 0;
  for (const auto& [p, j] : current.feature_of_point) {
    if (s.table.by_point.count(p) == 0) continue;
    if (kept.size() < 30) {
      while (s.table.by_point.count(wrong_point) == 0 || wrong_point == p) {
        ++wrong_point;
      }
      kept[j] = s.table.by_point.at(wrong_point++);
      current.frame.landmarks[j] = kept[j];
    } else if (temporary.size() < 30) {
      temporary.insert(j);
      current.frame.landmarks[j] =
          s.map.AddLandmark(s.scene.points()[p].position, nullptr);
    }
  }
  const Matcher matcher{MatcherOptions()};
  const int n = matcher.SearchByProjection(s.last, 7.f, &current.frame);
  EXPECT_GT(n, 800);
  for (const auto& [j, landmark] : kept) {
    EXPECT_EQ(current.frame.landmarks[j], landmark);
  }
  int replaced = 0;
  for (const uint32_t j : temporary) {
    const auto& landmark = current.frame.landmarks[j];
    replaced +=
        landmark != nullptr && s.table.PointOf(landmark) == current.truth[j];
  }
  EXPECT_GE(replaced, 28);
  // A second pass keeps every match and adds no landmark twice (only the
  // few the first pass's orientation filter dropped can come back).
  const std::vector<std::shared_ptr<Landmark>> first = current.frame.landmarks;
  const int again = matcher.SearchByProjection(s.last, 7.f, &current.frame);
  EXPECT_LT(again, n / 50);
  std::set<const Landmark*> seen;
  for (size_t j = 0; j < first.size(); ++j) {
    const auto& landmark = current.frame.landmarks[j];
    if (first[j] != nullptr) {
      EXPECT_EQ(landmark, first[j]);
    }
    if (landmark != nullptr) {
      EXPECT_TRUE(seen.insert(landmark.get()).second);
    }
  }
}

// One landmark seen at octave 3 in the last frame, one candidate feature at
// `octave` in the current frame, camera moved by dz along its axis.
int MatchAfterMotion(double baseline, double dz, int octave) {
  auto camera = MakeCamera();
  camera->pinhole.baseline_m = baseline;
  Map map;
  auto landmark = map.AddLandmark({0.4, 0.2, 4.0}, nullptr);
  landmark->descriptor = {1, 2, 3, 4};
  const auto project = [&](const Rigid3d& pose) -> Eigen::Vector2f {
    const Eigen::Vector2d uv = camera->Project(pose * landmark->position);
    return uv.cast<float>();
  };
  const Rigid3d last_pose = PoseAt({0, 0, 0}, 0);
  const Rigid3d current_pose = PoseAt({0, 0, dz}, 0);
  SceneFeature feature;
  feature.descriptor = landmark->descriptor;
  feature.pt = project(last_pose);
  feature.octave = 3;
  Rendered last = BuildFrame(camera, {feature}, last_pose, 0);
  last.frame.landmarks[0] = landmark;
  feature.pt = project(current_pose);
  feature.octave = octave;
  Rendered current = BuildFrame(camera, {feature}, current_pose, 1);
  return Matcher(MatcherOptions())
      .SearchByProjection(last.frame, 7.f, &current.frame);
}

TEST(MotionModelSearch, LevelWindowFollowsStereoMotion) {
  // Forward (> baseline): only octaves >= 3; backward: only <= 3.
  EXPECT_EQ(MatchAfterMotion(kBaseline, 0.3, 1), 0);
  EXPECT_EQ(MatchAfterMotion(kBaseline, 0.3, 5), 1);
  EXPECT_EQ(MatchAfterMotion(kBaseline, -0.3, 1), 1);
  EXPECT_EQ(MatchAfterMotion(kBaseline, -0.3, 5), 0);
  // Short motion, or mono (scale unknown): octaves 2..4.
  for (const auto& [baseline, dz] : std::vector<std::pair<double, double>>{
           {kBaseline, 0.05}, {0.0, 0.3}, {0.0, -0.3}}) {
    EXPECT_EQ(MatchAfterMotion(baseline, dz, 1), 0);
    EXPECT_EQ(MatchAfterMotion(baseline, dz, 2), 1);
    EXPECT_EQ(MatchAfterMotion(baseline, dz, 4), 1);
    EXPECT_EQ(MatchAfterMotion(baseline, dz, 5), 0);
  }
}

TEST(MotionModelSearch, RejectsBadInput) {
  TrackingScene s(SceneOptions{});
  Rendered current = s.scene.Render(PoseAt({0, 0, 0.05}, 0), 2);
  const Matcher matcher{MatcherOptions()};
  EXPECT_THROW(matcher.SearchByProjection(s.last, 0.f, &current.frame), Error);
  EXPECT_THROW(matcher.SearchByProjection(s.last, 7.f, nullptr), Error);
  SlamFrame no_slots = s.last;
  no_slots.landmarks.clear();
  EXPECT_THROW(matcher.SearchByProjection(no_slots, 7.f, &current.frame),
               Error);
  // Unsized slots are sized, not a crash.
  current.frame.landmarks.clear();
  current.frame.outlier.clear();
  EXPECT_GT(matcher.SearchByProjection(s.last, 7.f, &current.frame), 800);
  EXPECT_EQ(current.frame.outlier.size(), current.frame.size());
}

std::vector<ProjectedLandmark> Candidates(const TrackingScene& s,
                                          const Rigid3d& cam_from_world) {
  std::vector<ProjectedLandmark> candidates;
  for (const auto& [p, landmark] : s.table.by_point) {
    ProjectedLandmark projected;
    if (ProjectLandmark(*s.scene.camera(), cam_from_world, landmark, 0.5,
                        &projected)) {
      candidates.push_back(projected);
    }
  }
  return candidates;
}

TEST(LocalMapSearch, RecoversTrueMatchesInAboutAMillisecond) {
  SceneOptions options;
  options.num_points = 2600;
  options.seed = 5;
  TrackingScene s(options);
  const Rigid3d pose = PoseAt({-0.1, 0.02, 0.25}, -3.0);
  Rendered current = s.scene.Render(pose, 2);
  const std::vector<ProjectedLandmark> candidates = Candidates(s, pose);
  const Matcher matcher{MatcherOptions()};
  int n = matcher.SearchByProjection(candidates, 1.f, 0.8f, &current.frame);
  std::set<int> expected;
  for (const auto& c : candidates) expected.insert(s.table.PointOf(c.landmark));
  const MatchStats stats = s.Score(current, expected);

  constexpr int kRepeats = 20;
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < kRepeats; ++r) {
    current.frame.ResetMatches();
    n = matcher.SearchByProjection(candidates, 1.f, 0.8f, &current.frame);
  }
  const double ms = std::chrono::duration<double, std::milli>(
                        std::chrono::steady_clock::now() - start)
                        .count() /
                    kRepeats;
  std::printf(
      "local map: %zu candidates, %zu features, %d matches, expected "
      "%d, recall %.4f, wrong %.4f, %.3f ms\n",
      candidates.size(), current.frame.size(), n, stats.expected,
      stats.Recall(), stats.WrongRate(), ms);
  EXPECT_GT(candidates.size(), 1800u);
  EXPECT_EQ(n, stats.correct + stats.wrong);
  EXPECT_GT(stats.Recall(), 0.95);
  EXPECT_LT(stats.WrongRate(), 0.02);
  EXPECT_LT(ms, 15.0);  // ~1 ms in Release; loose for debug/busy machines.
}

TEST(LocalMapSearch, SkipsObservedLandmarksAndPresentCandidates) {
  TrackingScene s(SceneOptions{});
  const Rigid3d pose = PoseAt({0.05, 0, 0.1}, 1.0);
  Rendered current = s.scene.Render(pose, 2);
  const std::vector<ProjectedLandmark> candidates = Candidates(s, pose);
  // Correct matches from an earlier search stay and are not duplicated.
  std::map<uint32_t, std::shared_ptr<Landmark>> earlier;
  for (const auto& [p, j] : current.feature_of_point) {
    if (s.table.by_point.count(p) == 0 || earlier.size() >= 100) continue;
    earlier[j] = s.table.by_point.at(p);
    current.frame.landmarks[j] = earlier[j];
  }
  const Matcher matcher{MatcherOptions()};
  const int n =
      matcher.SearchByProjection(candidates, 1.f, 0.8f, &current.frame);
  EXPECT_GT(n, 800);
  int total = 0;
  std::set<const Landmark*> seen;
  for (const auto& landmark : current.frame.landmarks) {
    if (landmark == nullptr) continue;
    ++total;
    EXPECT_TRUE(seen.insert(landmark.get()).second);
  }
  EXPECT_EQ(total, n + 100);
  for (const auto& [j, landmark] : earlier) {
    EXPECT_EQ(current.frame.landmarks[j], landmark);
  }
}

TEST(LocalMapSearch, RatioTestOnlyBetweenSameLevels) {
  auto camera = MakeCamera();
  Map map;
  auto landmark = map.AddLandmark({0, 0, 4}, nullptr);
  Scene scene(SceneOptions{});
  landmark->descriptor = scene.RandomDescriptor();
  ProjectedLandmark candidate;
  candidate.landmark = landmark;
  candidate.uv = {300, 200};
  candidate.predicted_level = 2;
  const auto match_with_runner_up_at = [&](int runner_up_level) {
    SceneFeature best, runner_up;
    best.pt = {301, 200};
    best.octave = 2;
    best.descriptor = scene.Flip(landmark->descriptor, 10);
    runner_up.pt = {299, 201};
    runner_up.octave = runner_up_level;
    runner_up.descriptor = scene.Flip(landmark->descriptor, 11);
    Rendered frame = BuildFrame(camera, {runner_up, best}, Rigid3d(), 0);
    const int n = Matcher(MatcherOptions())
                      .SearchByProjection({candidate}, 1.f, 0.8f, &frame.frame);
    EXPECT_TRUE(n == 0 || frame.frame.landmarks[1] == landmark);
    return n;
  };
  EXPECT_EQ(match_with_runner_up_at(2), 0);  // 10 > 0.8 * 11: ambiguous.
  EXPECT_EQ(match_with_runner_up_at(1), 1);  // Other level: no ratio test.
  candidate.predicted_level = 8;
  SceneFeature f;
  Rendered frame = BuildFrame(camera, {f}, Rigid3d(), 0);
  EXPECT_THROW(Matcher(MatcherOptions())
                   .SearchByProjection({candidate}, 1.f, 0.8f, &frame.frame),
               Error);
}

}  // namespace
}  // namespace dcslam
