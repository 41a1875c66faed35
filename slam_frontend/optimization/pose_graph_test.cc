#include "slam_frontend/optimization/pose_graph.h"

#include <gtest/gtest.h>

#include <random>

#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/optimization_test_util.h"

namespace dcslam {
namespace {

using testing_util::PositionError;
using testing_util::RotationErrorDeg;

struct Loop {
  std::vector<Rigid3d> truth;    // cam_from_world
  std::vector<Rigid3d> initial;  // odometry chained from pose 0
  std::vector<PoseGraphEdge> edges;
  std::vector<char> fixed;
};

// 20 poses on a 10 m circle; odometry edges with a 0.5 deg/step yaw bias
// and small noise, plus one exact loop edge 19 -> 0.
Loop MakeLoop(uint64_t seed) {
  constexpr int kNumPoses = 20;
  Loop loop;
  for (int i = 0; i < kNumPoses; ++i) {
    const double angle = 2.0 * M_PI * i / kNumPoses;
    // Camera z (forward) along the tangent, y (down) along world y.
    const Eigen::Quaterniond world_from_cam_rotation(
        Eigen::AngleAxisd(-angle, Eigen::Vector3d::UnitY()));
    const Eigen::Vector3d center(10.0 * std::cos(angle), 0.2 * std::sin(angle),
                                 10.0 * std::sin(angle));
    loop.truth.push_back(Rigid3d(world_from_cam_rotation, center).Inverse());
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Quaterniond bias(
      Eigen::AngleAxisd(0.5 * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  loop.initial.push_back(loop.truth[0]);
  for (int i = 0; i + 1 < kNumPoses; ++i) {
    PoseGraphEdge e;
    e.a = i;
    e.b = i + 1;
    e.b_from_a = loop.truth[i + 1] * loop.truth[i].Inverse();
    const Eigen::Vector3d noise_rot =
        1e-3 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    e.b_from_a.rotation = (bias * ExpSO3(noise_rot) * e.b_from_a.rotation);
    e.b_from_a.translation +=
        0.005 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    loop.edges.push_back(e);
    loop.initial.push_back(e.b_from_a * loop.initial.back());
  }
  PoseGraphEdge closure;
  closure.a = kNumPoses - 1;
  closure.b = 0;
  closure.b_from_a = loop.truth[0] * loop.truth[kNumPoses - 1].Inverse();
  loop.edges.push_back(closure);
  loop.fixed.assign(kNumPoses, 0);
  loop.fixed[0] = 1;
  return loop;
}

void RmsErrors(const std::vector<Rigid3d>& poses,
               const std::vector<Rigid3d>& truth, double* position_m,
               double* rotation_deg) {
  double p = 0, r = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    p += std::pow(PositionError(poses[i], truth[i]), 2);
    r += std::pow(RotationErrorDeg(poses[i], truth[i]), 2);
  }
  *position_m = std::sqrt(p / poses.size());
  *rotation_deg = std::sqrt(r / poses.size());
}

TEST(PoseGraph, LoopClosureCorrectsDrift) {
  const Loop loop = MakeLoop(1);
  std::vector<Rigid3d> poses = loop.initial;
  double position_before, rotation_before;
  RmsErrors(poses, loop.truth, &position_before, &rotation_before);
  const PoseGraphResult result =
      OptimizePoseGraph(loop.edges, loop.fixed, PoseGraphOptions(), &poses);
  double position_after, rotation_after;
  RmsErrors(poses, loop.truth, &position_after, &rotation_after);
  std::printf(
      "Pose graph loop: RMS %.3f m / %.3f deg -> %.3f m / %.3f deg, "
      "cost %.3g -> %.3g in %d iterations\n",
      position_before, rotation_before, position_after, rotation_after,
      result.initial_cost, result.final_cost, result.iterations);
  EXPECT_LT(position_after, position_before / 5);
  EXPECT_LT(rotation_after, rotation_before / 5);
  EXPECT_LT(result.final_cost, result.initial_cost / 25);
  EXPECT_EQ(poses[0].rotation.coeffs(), loop.truth[0].rotation.coeffs());
}

TEST(PoseGraph, QuaternionSignInvariance) {
  const Loop loop = MakeLoop(2);
  std::vector<Rigid3d> poses = loop.initial;
  const PoseGraphResult result =
      OptimizePoseGraph(loop.edges, loop.fixed, PoseGraphOptions(), &poses);

  // Negate every other quaternion of the edges and the initial poses.
  std::vector<PoseGraphEdge> edges = loop.edges;
  for (size_t i = 0; i < edges.size(); i += 2) {
    edges[i].b_from_a.rotation.coeffs() *= -1;
  }
  std::vector<Rigid3d> flipped = loop.initial;
  for (size_t i = 1; i < flipped.size(); i += 2) {
    flipped[i].rotation.coeffs() *= -1;
  }
  const PoseGraphResult flipped_result =
      OptimizePoseGraph(edges, loop.fixed, PoseGraphOptions(), &flipped);
  EXPECT_NEAR(flipped_result.initial_cost, result.initial_cost,
              1e-9 * result.initial_cost);
  EXPECT_NEAR(flipped_result.final_cost, result.final_cost,
              1e-6 * result.initial_cost);
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_LT(PositionError(flipped[i], poses[i]), 1e-6) << i;
    EXPECT_LT(RotationErrorDeg(flipped[i], poses[i]), 1e-5) << i;
  }
}

TEST(PoseGraph, PosesWithoutEdgesUnchanged) {
  Loop loop = MakeLoop(3);
  std::vector<Rigid3d> poses = loop.initial;
  poses.push_back(Rigid3d(Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5),
                          Eigen::Vector3d(1, 2, 3)));
  loop.fixed.push_back(0);
  const Rigid3d isolated = poses.back();
  OptimizePoseGraph(loop.edges, loop.fixed, PoseGraphOptions(), &poses);
  EXPECT_EQ(poses.back().rotation.coeffs(), isolated.rotation.coeffs());
  EXPECT_EQ(poses.back().translation, isolated.translation);
}

TEST(PoseGraph, BadInputThrows) {
  const Loop loop = MakeLoop(4);
  std::vector<Rigid3d> poses = loop.initial;
  const PoseGraphOptions options;
  std::vector<PoseGraphEdge> edges = loop.edges;
  edges[2].b = 20;
  EXPECT_THROW(OptimizePoseGraph(edges, loop.fixed, options, &poses), Error);
  edges = loop.edges;
  edges[2].b = edges[2].a;
  EXPECT_THROW(OptimizePoseGraph(edges, loop.fixed, options, &poses), Error);
  edges = loop.edges;
  edges[2].weight = 0;
  EXPECT_THROW(OptimizePoseGraph(edges, loop.fixed, options, &poses), Error);
  std::vector<char> fixed = loop.fixed;
  fixed.pop_back();
  EXPECT_THROW(OptimizePoseGraph(loop.edges, fixed, options, &poses), Error);
  PoseGraphOptions bad = options;
  bad.translation_weight = -1;
  EXPECT_THROW(OptimizePoseGraph(loop.edges, loop.fixed, bad, &poses), Error);
}

}  // namespace
}  // namespace dcslam
