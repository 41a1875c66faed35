#include "slam_frontend/optimization/dual_cost_functions.h"

#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "colmap_ext/sensor/camera.h"

namespace dcslam {
namespace {

using RowMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Parameter blocks as owned vectors; `quaternion` marks rotation blocks.
struct Blocks {
  std::vector<std::vector<double>> values;
  std::vector<bool> quaternion;

  void AddPose(const Rigid3d& pose) {
    const Eigen::Vector4d q = pose.rotation.coeffs();
    values.push_back({q[0], q[1], q[2], q[3]});
    values.push_back(
        {pose.translation[0], pose.translation[1], pose.translation[2]});
    quaternion.push_back(true);
    quaternion.push_back(false);
  }
  void Add(const std::vector<double>& block) {
    values.push_back(block);
    quaternion.push_back(false);
  }
};

Eigen::VectorXd Evaluate(const ceres::CostFunction& cost, const Blocks& blocks,
                         std::vector<RowMatrix>* jacobians = nullptr) {
  std::vector<const double*> params;
  for (const auto& b : blocks.values) params.push_back(b.data());
  Eigen::VectorXd residuals(cost.num_residuals());
  std::vector<RowMatrix> storage;
  std::vector<double*> ptrs;
  for (const int size : cost.parameter_block_sizes()) {
    storage.emplace_back(cost.num_residuals(), size);
    ptrs.push_back(storage.back().data());
  }
  EXPECT_TRUE(cost.Evaluate(params.data(), residuals.data(),
                            jacobians ? ptrs.data() : nullptr));
  if (jacobians) *jacobians = storage;
  return residuals;
}

// Checks every block's Jacobian against central differences in its tangent
// space (quaternions through EigenQuaternionManifold::Plus).
void ExpectJacobiansMatchNumeric(const ceres::CostFunction& cost,
                                 const Blocks& blocks, double tolerance,
                                 double step = 1e-6) {
  std::vector<RowMatrix> jacobians;
  Evaluate(cost, blocks, &jacobians);
  const ceres::EigenQuaternionManifold manifold;
  for (size_t b = 0; b < blocks.values.size(); ++b) {
    const bool is_q = blocks.quaternion[b];
    const int tangent = is_q ? 3 : static_cast<int>(blocks.values[b].size());
    RowMatrix analytic = jacobians[b];
    if (is_q) {
      Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian;
      manifold.PlusJacobian(blocks.values[b].data(), plus_jacobian.data());
      analytic = jacobians[b] * plus_jacobian;
    }
    RowMatrix numeric(cost.num_residuals(), tangent);
    for (int k = 0; k < tangent; ++k) {
      Eigen::VectorXd r[2];
      for (int s = 0; s < 2; ++s) {
        Blocks moved = blocks;
        const double h = s == 0 ? step : -step;
        if (is_q) {
          Eigen::Vector3d delta = Eigen::Vector3d::Zero();
          delta[k] = h;
          manifold.Plus(blocks.values[b].data(), delta.data(),
                        moved.values[b].data());
        } else {
          moved.values[b][k] += h;
        }
        r[s] = Evaluate(cost, moved);
      }
      numeric.col(k) = (r[0] - r[1]) / (2 * step);
    }
    EXPECT_LT((analytic - numeric).norm(),
              tolerance * std::max(1.0, numeric.norm()))
        << "block " << b << "\nanalytic\n"
        << analytic << "\nnumeric\n"
        << numeric;
  }
}

// A curved, tilting trajectory at 30 Hz over 3 s (a turn with sway).
Trajectory CurvedTrajectory() {
  Trajectory trajectory;
  for (int k = 0; k <= 90; ++k) {
    const double t = k / 30.0;
    const double yaw = 0.8 * t + 0.2 * std::sin(2.0 * t);
    const Eigen::Quaterniond q(
        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(0.1 * std::sin(5.0 * t), Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(-1.9, Eigen::Vector3d::UnitX()));
    const Eigen::Vector3d p(2.0 * std::sin(0.8 * t), 2.0 * std::cos(0.8 * t),
                            1.0 + 0.05 * std::sin(6.0 * t));
    trajectory.Add(1'000'000'000 + k * 33'333'333LL, Rigid3d(q, p));
  }
  return trajectory;
}

const Rigid3d kCam0FromCam2(Eigen::Quaterniond(Eigen::AngleAxisd(
                                1.1,
                                Eigen::Vector3d(1, 0.1, 0.05).normalized())),
                            Eigen::Vector3d(0.02, -0.2, 0.25));

Rigid3d Perturb(const Rigid3d& pose, double rot, double trans) {
  return Rigid3d(
      (pose.rotation * ExpSO3<double>(Eigen::Vector3d(rot, -0.5 * rot, rot)))
          .normalized(),
      pose.translation + Eigen::Vector3d(trans, 2 * trans, -trans));
}

Blocks PoseCostBlocks(const Rigid3d& cam2_from_world,
                      const Rigid3d& cam0_from_cam2, double offset,
                      double correction) {
  Blocks blocks;
  blocks.AddPose(cam2_from_world);
  blocks.AddPose(cam0_from_cam2);
  blocks.Add({offset});
  blocks.Add({correction});
  return blocks;
}

TEST(DualCostFunctions, PoseConstraintZeroWhenConsistent) {
  const Trajectory trajectory = CurvedTrajectory();
  const Matrix6d info = SE3SqrtInformation(0.01, 0.01);
  // Mid-segment time, reached as base + offset + correction.
  const double t = 1.2345;
  Rigid3d world_from_cam0;
  ASSERT_TRUE(trajectory.InterpolateAt(t, &world_from_cam0));
  const Rigid3d cam2_from_world = (world_from_cam0 * kCam0FromCam2).Inverse();
  const TrajectorySpan span = ValidTrajectorySpans(trajectory).at(0);
  const auto cost = CreateTrajectoryPoseCost(&trajectory, span, 1.2, info);
  const Eigen::VectorXd r = Evaluate(
      *cost, PoseCostBlocks(cam2_from_world, kCam0FromCam2, 0.03, 0.0045));
  EXPECT_LT(r.norm(), 1e-9);
  // A 1 cm / 0.01 rad error shows up as about one sigma per axis.
  const Eigen::VectorXd off =
      Evaluate(*cost, PoseCostBlocks(Perturb(cam2_from_world, 0.01, 0.01),
                                     kCam0FromCam2, 0.03, 0.0045));
  EXPECT_GT(off.norm(), 1.0);
}

TEST(DualCostFunctions, PoseConstraintExtrapolatesBeyondItsSpan) {
  // Two spans: a break before the knot at 1.5 s.
  const Trajectory curved = CurvedTrajectory();
  Trajectory trajectory;
  for (const TimedPose& knot : curved.knots()) {
    trajectory.Add(knot.timestamp_ns, knot.world_from_cam,
                   knot.timestamp_ns == curved.knots()[45].timestamp_ns);
  }
  const std::vector<TrajectorySpan> spans = ValidTrajectorySpans(trajectory);
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_EQ(spans[0].first_knot, 0u);
  EXPECT_EQ(spans[0].last_knot, 44u);
  EXPECT_EQ(spans[1].first_knot, 45u);
  EXPECT_EQ(spans[1].last_knot, 90u);
  const Matrix6d info = SE3SqrtInformation(0.01, 0.01);
  const double end =
      trajectory.ToRelativeSeconds(trajectory.knots()[44].timestamp_ns);
  const Rigid3d last = trajectory.knots()[44].world_from_cam;
  const Rigid3d cam2_from_world = (last * kCam0FromCam2).Inverse();
  const auto cost = CreateTrajectoryPoseCost(&trajectory, spans[0], end, info);
  // Continuous across the span's end (the knot at the break) and smooth
  // beyond it, instead of a failed evaluation; also beyond the start.
  for (const double dt : {0.0, -1e-7, 1e-7, 0.02, -2.0}) {
    const Eigen::VectorXd r = Evaluate(
        *cost, PoseCostBlocks(cam2_from_world, kCam0FromCam2, dt, 0.0));
    EXPECT_TRUE(r.allFinite());
    if (std::abs(dt) < 1e-6) {
      EXPECT_LT(r.norm(), 1e-3) << dt;
    }
    if (dt > 0.01 || dt < -1) {
      EXPECT_GT(r.norm(), 1.0) << dt;
    }
  }
  ExpectJacobiansMatchNumeric(
      *cost, PoseCostBlocks(cam2_from_world, kCam0FromCam2, 0.02, 0.0), 1e-6);
  ExpectJacobiansMatchNumeric(
      *cost, PoseCostBlocks(cam2_from_world, kCam0FromCam2, -1.9, 0.0), 1e-6);
  EXPECT_THROW(CreateTrajectoryPoseCost(&trajectory, {5, 5}, 0.0, info), Error);
  EXPECT_THROW(CreateTrajectoryPoseCost(&trajectory, {0, 91}, 0.0, info),
               Error);
}

TEST(DualCostFunctions, PoseConstraintJacobiansMatchNumeric) {
  const Trajectory trajectory = CurvedTrajectory();
  const Matrix6d info = SE3SqrtInformation(0.02, 0.05);
  // Mid-segment times on the curve; consistent and perturbed states.
  for (const double t : {0.51, 1.2345, 2.71}) {
    Rigid3d world_from_cam0;
    ASSERT_TRUE(trajectory.InterpolateAt(t, &world_from_cam0));
    const Rigid3d consistent = (world_from_cam0 * kCam0FromCam2).Inverse();
    for (const double error : {0.0, 0.05}) {
      const auto cost = CreateTrajectoryPoseCost(
          &trajectory, ValidTrajectorySpans(trajectory).at(0), t - 0.004, info);
      const Blocks blocks =
          PoseCostBlocks(Perturb(consistent, error, error),
                         Perturb(kCam0FromCam2, error, -error), 0.003, 0.001);
      // Steps of 1e-6 s stay inside the 33 ms segment.
      ExpectJacobiansMatchNumeric(*cost, blocks, 1e-6);
      // d/dt is the same through the offset and the correction.
      std::vector<RowMatrix> j;
      Evaluate(*cost, blocks, &j);
      EXPECT_LT((j[4] - j[5]).norm(), 1e-12);
      EXPECT_GT(j[4].norm(), 1.0);  // The curve moves: time matters.
    }
  }
}

TEST(DualCostFunctions, CorrectedPoseConstraint) {
  const Trajectory trajectory = CurvedTrajectory();
  const Matrix6d info = SE3SqrtInformation(0.02, 0.05);
  TrajectoryControlInterval interval;
  interval.t0_s = 1.0;
  interval.t1_s = 2.0;
  ASSERT_TRUE(trajectory.InterpolateAt(1.0, &interval.world_from_cam0_t0));
  ASSERT_TRUE(trajectory.InterpolateAt(2.0, &interval.world_from_cam0_t1));
  const double t = 1.37;
  Rigid3d original;
  ASSERT_TRUE(trajectory.InterpolateAt(t, &original));
  const Rigid3d cam2_from_world = (original * kCam0FromCam2).Inverse();
  const TrajectorySpan span = ValidTrajectorySpans(trajectory).at(0);
  const auto plain = CreateTrajectoryPoseCost(&trajectory, span, t, info);
  const auto corrected =
      CreateCorrectedTrajectoryPoseCost(&trajectory, span, t, interval, info);
  Blocks blocks = PoseCostBlocks(Perturb(cam2_from_world, 0.01, 0.02),
                                 kCam0FromCam2, 0.0, 0.0);
  const Eigen::VectorXd r_plain = Evaluate(*plain, blocks);
  // Controls at their original poses: the plain constraint.
  Blocks with_controls = blocks;
  with_controls.AddPose(interval.world_from_cam0_t0);
  with_controls.AddPose(interval.world_from_cam0_t1);
  EXPECT_LT((Evaluate(*corrected, with_controls) - r_plain).norm(), 1e-9);

  // One rigid correction on both controls moves the pose rigidly.
  const Rigid3d correction = Perturb(Rigid3d(), 0.03, 0.1);
  const Rigid3d c0 = correction * interval.world_from_cam0_t0;
  const Rigid3d c1 = correction * interval.world_from_cam0_t1;
  const Rigid3d moved = CorrectedWorldFromCam0(interval, c0, c1, t, original);
  const Rigid3d expected = correction * original;
  EXPECT_LT((moved.translation - expected.translation).norm(), 1e-12);
  EXPECT_LT(RotationAngleDeg(moved.rotation.conjugate() * expected.rotation),
            1e-9);
  // Different corrections: the ends follow their own control.
  const Rigid3d c1_other = Perturb(interval.world_from_cam0_t1, 0.02, -0.05);
  const Rigid3d at_end = CorrectedWorldFromCam0(interval, c0, c1_other, 2.0,
                                                interval.world_from_cam0_t1);
  EXPECT_LT((at_end.translation - c1_other.translation).norm(), 1e-12);
  const Rigid3d at_start = CorrectedWorldFromCam0(interval, c0, c1_other, 1.0,
                                                  interval.world_from_cam0_t0);
  EXPECT_LT((at_start.translation - c0.translation).norm(), 1e-12);

  Blocks perturbed = blocks;
  perturbed.AddPose(c0);
  perturbed.AddPose(c1_other);
  ExpectJacobiansMatchNumeric(*corrected, perturbed, 1e-6);
}

TEST(DualCostFunctions, RelativeMotionAndScalarPrior) {
  const Trajectory trajectory = CurvedTrajectory();
  Rigid3d a, b;
  ASSERT_TRUE(trajectory.InterpolateAt(0.4, &a));
  ASSERT_TRUE(trajectory.InterpolateAt(1.4, &b));
  const auto cost = CreateControlRelativeMotionCost(
      a.Inverse() * b, SE3SqrtInformation(0.001, 0.01));
  Blocks blocks;
  blocks.AddPose(a);
  blocks.AddPose(b);
  EXPECT_LT(Evaluate(*cost, blocks).norm(), 1e-9);
  // A common world-frame motion keeps the relative motion.
  const Rigid3d g = Perturb(Rigid3d(), 0.3, 5.0);
  Blocks moved;
  moved.AddPose(g * a);
  moved.AddPose(g * b);
  EXPECT_LT(Evaluate(*cost, moved).norm(), 1e-9);
  // 1 cm along b's x axis: residual 1 (sigma 1 cm) in rho.
  Blocks shifted;
  shifted.AddPose(a);
  shifted.AddPose(
      b * Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.01, 0, 0)));
  const Eigen::VectorXd r = Evaluate(*cost, shifted);
  EXPECT_NEAR(r[3], 1.0, 1e-6);
  EXPECT_LT(r.head<3>().norm() + r.tail<2>().norm(), 1e-6);
  blocks.values[3][0] += 0.02;
  ExpectJacobiansMatchNumeric(*cost, blocks, 1e-6);

  const auto prior = CreateScalarPriorCost(0.25, 0.01);
  Blocks x;
  x.Add({0.27});
  EXPECT_NEAR(Evaluate(*prior, x)[0], 2.0, 1e-12);
  ExpectJacobiansMatchNumeric(*prior, x, 1e-8);
  EXPECT_THROW(CreateScalarPriorCost(0.0, -1.0), Error);
  EXPECT_THROW(SE3SqrtInformation(0.0, 1.0), Error);
}

TEST(DualCostFunctions, ReprojectionMatchesCamera) {
  Camera opencv = Camera::CreateFromModelName(1, "OPENCV", 1500, 2000, 1500);
  opencv.params = {1500, 1502, 1003, 748, -0.08, 0.02, 4e-4, -2.5e-4};
  Camera fisheye =
      Camera::CreateFromModelName(2, "OPENCV_FISHEYE", 600, 1280, 960);
  fisheye.params = {600, 601, 641, 479, 0.05, -0.01, 0.002, -0.0005};
  Camera radial =
      Camera::CreateFromModelName(3, "SIMPLE_RADIAL", 900, 800, 600);
  radial.params = {900, 401, 299, -0.05};
  const Rigid3d cam_from_world(Eigen::Quaterniond(Eigen::AngleAxisd(
                                   0.3, Eigen::Vector3d(1, 2, 3).normalized())),
                               Eigen::Vector3d(0.1, -0.2, 0.5));
  const Eigen::Vector3d point(0.3, -0.25, 1.4);
  for (const Camera& camera : {opencv, fisheye, radial}) {
    const Eigen::Vector2d projected = camera.ImgFromCam(cam_from_world * point);
    const Eigen::Vector2d observed = projected + Eigen::Vector2d(1.5, -0.75);
    const auto cost = CreateCameraReprojectionCost(camera.model_id, observed);
    ASSERT_EQ(cost->parameter_block_sizes().back(),
              static_cast<int>(camera.params.size()));
    Blocks blocks;
    blocks.AddPose(cam_from_world);
    blocks.Add({point.x(), point.y(), point.z()});
    blocks.Add(camera.params);
    std::vector<RowMatrix> j;
    const Eigen::VectorXd r = Evaluate(*cost, blocks, &j);
    EXPECT_LT((r - (observed - projected)).norm(), 1e-9) << camera.ModelName();
    ExpectJacobiansMatchNumeric(*cost, blocks, 1e-6);
    // Camera baked in: same residual and pose/point Jacobians.
    const auto fixed = CreateFixedCameraReprojectionCost(
        camera.model_id, camera.params, observed);
    Blocks without_camera = blocks;
    without_camera.values.pop_back();
    without_camera.quaternion.pop_back();
    std::vector<RowMatrix> jf;
    EXPECT_LT((Evaluate(*fixed, without_camera, &jf) - r).norm(), 1e-12);
    for (int b = 0; b < 3; ++b) EXPECT_LT((jf[b] - j[b]).norm(), 1e-9);
  }
  EXPECT_THROW(CreateFixedCameraReprojectionCost(opencv.model_id, {1.0, 2.0},
                                                 Eigen::Vector2d::Zero()),
               Error);
  EXPECT_THROW(CreateCameraReprojectionCost(static_cast<CameraModelId>(42),
                                            Eigen::Vector2d::Zero()),
               Error);
}

}  // namespace
}  // namespace dcslam
