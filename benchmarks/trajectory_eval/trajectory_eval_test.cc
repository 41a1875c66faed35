#include "benchmarks/trajectory_eval/trajectory_eval.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

constexpr int64_t kMs = 1000000;

// A helix turning about z: non-collinear, so every alignment is defined.
std::vector<TimedPose> Helix(int n) {
  std::vector<TimedPose> poses;
  for (int k = 0; k < n; ++k) {
    const double a = 0.3 * k;
    TimedPose p;
    p.timestamp_ns = k * 100 * kMs;
    p.world_from_cam.rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
    p.world_from_cam.translation =
        Eigen::Vector3d(3.0 * std::cos(a), 3.0 * std::sin(a), 0.1 * k);
    poses.push_back(p);
  }
  return poses;
}

// Poses along +x, spaced `step` metres, identity orientation.
std::vector<TimedPose> Line(int n, double step) {
  std::vector<TimedPose> poses(n);
  for (int k = 0; k < n; ++k) {
    poses[k].timestamp_ns = k * 100 * kMs;
    poses[k].world_from_cam.translation = Eigen::Vector3d(step * k, 0, 0);
  }
  return poses;
}

TEST(TrajectoryEvalTest, IdenticalTrajectoriesHaveZeroError) {
  const std::vector<TimedPose> traj = Helix(30);
  const TrajectoryEvalResult r =
      EvaluateTrajectory(traj, traj, TrajectoryEvalOptions());
  EXPECT_EQ(r.num_estimate, 30u);
  EXPECT_EQ(r.num_reference, 30u);
  EXPECT_EQ(r.num_associated, 30u);
  EXPECT_NEAR(r.reference_from_estimate.scale, 1.0, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.ate_translation_m.max, 0.0, 1e-9);
  EXPECT_GT(r.rpe_translation_m.count, 0u);
  EXPECT_NEAR(r.rpe_translation_m.max, 0.0, 1e-9);
  EXPECT_NEAR(r.rpe_rotation_deg.max, 0.0, 1e-6);
  EXPECT_NEAR(r.ate_rmse_percent_of_path(), 0.0, 1e-9);
}

TEST(TrajectoryEvalTest, RigidTransformIsRecoveredBySe3Alignment) {
  const std::vector<TimedPose> estimate = Helix(30);
  const Rigid3d ref_from_est(Eigen::Quaterniond(Eigen::AngleAxisd(
                                 0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                             Eigen::Vector3d(1.0, -2.0, 0.5));
  std::vector<TimedPose> reference = estimate;
  for (TimedPose& p : reference) {
    p.world_from_cam = ref_from_est * p.world_from_cam;
  }
  const TrajectoryEvalResult r =
      EvaluateTrajectory(estimate, reference, TrajectoryEvalOptions());
  EXPECT_NEAR(r.ate_translation_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.rpe_translation_m.max, 0.0, 1e-9);
  EXPECT_NEAR(r.rpe_rotation_deg.max, 0.0, 1e-6);
  EXPECT_NEAR(r.reference_from_estimate.scale, 1.0, 1e-12);
  EXPECT_NEAR(
      r.reference_from_estimate.rotation.angularDistance(ref_from_est.rotation),
      0.0, 1e-9);
  EXPECT_LT(
      (r.reference_from_estimate.translation - ref_from_est.translation).norm(),
      1e-9);
}

TEST(TrajectoryEvalTest, HalfOffsetLineWithoutAlignment) {
  // 10 poses 1 m apart; the last 5 shifted 0.1 m in y. Errors: 5 x 0, 5 x 0.1.
  const std::vector<TimedPose> reference = Line(10, 1.0);
  std::vector<TimedPose> estimate = reference;
  for (int k = 5; k < 10; ++k) estimate[k].world_from_cam.translation.y() = 0.1;
  TrajectoryEvalOptions options;
  options.align = false;
  const TrajectoryEvalResult r =
      EvaluateTrajectory(estimate, reference, options);
  EXPECT_EQ(r.ate_translation_m.count, 10u);
  EXPECT_NEAR(r.ate_translation_m.rmse, std::sqrt(0.005), 1e-12);
  EXPECT_NEAR(r.ate_translation_m.mean, 0.05, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.median, 0.05, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.std, 0.05, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.min, 0.0, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.max, 0.1, 1e-12);
  EXPECT_NEAR(r.path_length_m, 9.0, 1e-12);
  EXPECT_NEAR(r.ate_rmse_percent_of_path(), 100.0 * std::sqrt(0.005) / 9.0,
              1e-10);
  // RPE ids 1..9 give pairs (1,2)..(8,9); only (4,5) crosses the step.
  EXPECT_EQ(r.rpe_translation_m.count, 8u);
  EXPECT_NEAR(r.rpe_translation_m.max, 0.1, 1e-12);
  EXPECT_NEAR(r.rpe_translation_m.mean, 0.1 / 8.0, 1e-12);
  EXPECT_NEAR(r.rpe_translation_m.median, 0.0, 1e-12);

  // A line leaves the rotation about it undefined: a clear error, not noise.
  options.align = true;
  EXPECT_THROW(EvaluateTrajectory(estimate, reference, options), Error);
}

TEST(TrajectoryEvalTest, ScaleIsRecoveredBySim3Only) {
  const std::vector<TimedPose> reference = Helix(30);
  std::vector<TimedPose> estimate = reference;
  for (TimedPose& p : estimate) p.world_from_cam.translation *= 2.0;

  TrajectoryEvalOptions options;
  options.alignment = AlignmentModel::kSim3;
  const TrajectoryEvalResult sim3 =
      EvaluateTrajectory(estimate, reference, options);
  EXPECT_NEAR(sim3.reference_from_estimate.scale, 0.5, 1e-12);
  EXPECT_NEAR(sim3.ate_translation_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(sim3.rpe_translation_m.max, 0.0, 1e-9);

  // Rigid: rotation stays identity (the cross-covariance is symmetric PSD)
  // and translation -centroid, so each residual is |p_k - centroid|.
  options.alignment = AlignmentModel::kRigid3;
  const TrajectoryEvalResult se3 =
      EvaluateTrajectory(estimate, reference, options);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const TimedPose& p : reference) centroid += p.world_from_cam.translation;
  centroid /= reference.size();
  double sum_sq = 0.0;
  for (const TimedPose& p : reference) {
    sum_sq += (p.world_from_cam.translation - centroid).squaredNorm();
  }
  const double expected_rmse = std::sqrt(sum_sq / reference.size());
  EXPECT_GT(expected_rmse, 1.0);
  EXPECT_NEAR(se3.reference_from_estimate.scale, 1.0, 1e-12);
  EXPECT_NEAR(se3.ate_translation_m.rmse, expected_rmse, 1e-9);
}

TEST(TrajectoryEvalTest, AssociatesJitteredAndOffsetTimestamps) {
  const std::vector<TimedPose> reference = Helix(10);  // t = k * 100 ms.
  const int64_t offset_ns = 50000 * kMs;
  std::vector<TimedPose> estimate = reference;
  for (size_t k = 0; k < estimate.size(); ++k) {
    const int64_t jitter = (k % 2 == 0 ? 3 : -3) * kMs;
    estimate[k].timestamp_ns = reference[k].timestamp_ns - offset_ns + jitter;
  }
  // Outliers that must not associate; their poses would spoil the ATE.
  TimedPose far_off;
  far_off.world_from_cam.translation = Eigen::Vector3d(100, 100, 100);
  far_off.timestamp_ns = 450 * kMs - offset_ns;  // 50 ms from any reference.
  estimate.push_back(far_off);
  far_off.timestamp_ns = 304 * kMs - offset_ns;  // Ref 3 already has 297 ms.
  estimate.push_back(far_off);

  TrajectoryEvalOptions options;
  options.time_offset_ns = offset_ns;
  const TrajectoryEvalResult r =
      EvaluateTrajectory(estimate, reference, options);
  EXPECT_EQ(r.num_estimate, 12u);
  EXPECT_EQ(r.num_associated, 10u);
  EXPECT_NEAR(r.ate_translation_m.max, 0.0, 1e-9);

  // A tolerance below the jitter associates nothing.
  options.max_time_difference_ns = 2 * kMs;
  EXPECT_THROW(EvaluateTrajectory(estimate, reference, options), Error);
  // Without the offset nothing lines up either.
  options = TrajectoryEvalOptions();
  EXPECT_THROW(EvaluateTrajectory(estimate, reference, options), Error);
}

TEST(TrajectoryEvalTest, RpeOfOnePercentScaleDrift) {
  // 0..10 m in 0.5 m steps; the estimate is stretched by 1.01.
  const std::vector<TimedPose> reference = Line(21, 0.5);
  std::vector<TimedPose> estimate = reference;
  for (TimedPose& p : estimate) p.world_from_cam.translation *= 1.01;
  TrajectoryEvalOptions options;
  options.align = false;  // A line cannot be aligned; compare as given.
  options.rpe_delta_m = 1.0;
  const TrajectoryEvalResult r =
      EvaluateTrajectory(estimate, reference, options);
  EXPECT_NEAR(r.path_length_m, 10.0, 1e-12);
  // ids 2, 4, ..., 20: 9 pairs, each 1 m in the reference and 1.01 m in
  // the estimate.
  EXPECT_EQ(r.rpe_translation_m.count, 9u);
  EXPECT_NEAR(r.rpe_translation_m.mean, 0.01, 1e-12);
  EXPECT_NEAR(r.rpe_translation_m.rmse, 0.01, 1e-12);
  EXPECT_NEAR(r.rpe_translation_m.std, 0.0, 1e-12);
  EXPECT_NEAR(r.rpe_rotation_deg.max, 0.0, 1e-12);
  // ATE: 0.01 * x_k, x_k = 0.5 k: mean 0.05, rms 0.01 * sqrt(0.25 * 2870 / 21).
  EXPECT_NEAR(r.ate_translation_m.mean, 0.05, 1e-12);
  EXPECT_NEAR(r.ate_translation_m.rmse, 0.01 * std::sqrt(0.25 * 2870.0 / 21.0),
              1e-12);
  EXPECT_NEAR(r.ate_translation_m.max, 0.1, 1e-12);
}

TEST(TrajectoryEvalTest, RpeRotationOfConstantYawDrift) {
  // Each estimate pose turns an extra 1 degree per metre about its own z.
  const std::vector<TimedPose> reference = Line(11, 1.0);
  std::vector<TimedPose> estimate = reference;
  for (size_t k = 0; k < estimate.size(); ++k) {
    estimate[k].world_from_cam.rotation = Eigen::Quaterniond(
        Eigen::AngleAxisd(k * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  }
  TrajectoryEvalOptions options;
  options.align = false;
  const TrajectoryEvalResult r =
      EvaluateTrajectory(estimate, reference, options);
  // Pairs (i, i+1), i = 1..9: the rotation error is Rz(1 deg); the
  // estimate's 1 m step is seen rotated by -i deg in frame i, so the
  // translation error is the chord 2 sin(i/2 deg).
  EXPECT_EQ(r.rpe_rotation_deg.count, 9u);
  EXPECT_NEAR(r.rpe_rotation_deg.mean, 1.0, 1e-9);
  EXPECT_NEAR(r.rpe_rotation_deg.std, 0.0, 1e-9);
  const double deg = M_PI / 180.0;
  EXPECT_NEAR(r.rpe_translation_m.min, 2.0 * std::sin(0.5 * deg), 1e-12);
  EXPECT_NEAR(r.rpe_translation_m.max, 2.0 * std::sin(4.5 * deg), 1e-12);
}

TEST(TrajectoryEvalTest, TooFewAssociatedPosesThrows) {
  const std::vector<TimedPose> traj = Helix(2);
  try {
    EvaluateTrajectory(traj, traj, TrajectoryEvalOptions());
    FAIL() << "expected dcslam::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("need at least 3"), std::string::npos);
  }
  EXPECT_THROW(EvaluateTrajectory({}, Helix(10), TrajectoryEvalOptions()),
               Error);
}

TEST(TrajectoryEvalTest, InvalidOptionsThrow) {
  TrajectoryEvalOptions options;
  options.rpe_delta_m = 0.0;
  EXPECT_THROW(options.Check(), Error);
  options = TrajectoryEvalOptions();
  options.max_time_difference_ns = -1;
  EXPECT_THROW(options.Check(), Error);
}

TEST(TrajectoryEvalTest, ErrorStatsOddCountAndEmpty) {
  const ErrorStats s = ComputeErrorStats({3.0, 1.0, 2.0});
  EXPECT_EQ(s.count, 3u);
  EXPECT_DOUBLE_EQ(s.median, 2.0);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(14.0 / 3.0));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.0 / 3.0));
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 3.0);
  EXPECT_EQ(ComputeErrorStats({}).count, 0u);
}

TEST(TrajectoryEvalTest, JsonHasTheReportedFields) {
  const std::vector<TimedPose> traj = Helix(20);
  const Json j =
      EvaluateTrajectory(traj, traj, TrajectoryEvalOptions()).ToJson();
  EXPECT_EQ(j.at("num_associated").AsInt(), 20);
  EXPECT_NEAR(j.at("reference_from_estimate").at("scale").AsDouble(), 1.0,
              1e-12);
  EXPECT_EQ(j.at("ate_translation_m").at("count").AsInt(), 20);
  EXPECT_TRUE(j.at("rpe_rotation_deg").contains("median"));
  EXPECT_GT(j.at("path_length_m").AsDouble(), 0.0);
  EXPECT_FALSE(j.Dump().empty());
}

}  // namespace
}  // namespace dcslam
