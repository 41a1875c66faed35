// refine_trajectory: drift correction on a two-pass survey, and the
// TrajectoryCorrection model.
#include <gtest/gtest.h>

#include "colmap_ext/util/timer.h"
#include "slam_frontend/optimization/dual_bundle_adjuster.h"
#include "slam_frontend/optimization/dual_bundle_adjuster_test_scene.h"

namespace dcslam {
namespace dual_test {
namespace {

TEST(DualBundleAdjuster, RefineTrajectoryCorrectsDrift) {
  // The stereo drifts on pass 2 (yaw bias, climb); the documentation images
  // of both passes share landmarks where the lanes overlap.
  SceneOptions o;
  o.drift_yaw_deg_per_m = 0.15;
  o.drift_z_per_m = 0.004;
  o.drift_start_s = 13.9;  // End of the first U-turn.
  const Scene scene = MakeScene(o);
  ASSERT_GT(scene.pass2_start_s, o.drift_start_s - 0.5);
  ASSERT_LT(scene.pass2_start_s, o.drift_start_s + 0.5);
  const auto [drift_rms, drift_max] =
      TrajectoryError(scene.localization, scene.truth);
  const auto [drift_shape_rms, drift_shape_max] =
      TrajectoryError(scene.localization, scene.truth, true);

  DualBundleAdjusterOptions options;
  Scene off = scene;
  const DualBundleResult r_off = AdjustDualBundle(
      MakeInput(off, o, 0.02, 0.005, 0.3), options, &off.model);
  options.refine_trajectory = true;
  Scene on = scene;
  const Timer timer;
  const DualBundleResult r_on =
      AdjustDualBundle(MakeInput(on, o, 0.02, 0.005, 0.3), options, &on.model);
  const double ms = timer.ElapsedMs();
  ASSERT_FALSE(r_off.refined_trajectory.has_value());
  ASSERT_TRUE(r_on.refined_trajectory.has_value());
  const auto [on_rms, on_max] =
      TrajectoryError(*r_on.refined_trajectory, scene.truth);
  const auto [on_shape_rms, on_shape_max] =
      TrajectoryError(*r_on.refined_trajectory, scene.truth, true);
  const PoseErrors doc_off = ImageErrors(scene, off.model, 2);
  const PoseErrors doc_on = ImageErrors(scene, on.model, 2);
  std::cout << "knot errors: injected rms " << drift_rms * 1e3 << " mm max "
            << drift_max * 1e3 << " mm; refined rms " << on_rms * 1e3
            << " mm max " << on_max * 1e3 << " mm. After rigid alignment: "
            << "injected rms " << drift_shape_rms * 1e3 << " mm max "
            << drift_shape_max * 1e3 << " mm; refined rms "
            << on_shape_rms * 1e3 << " mm max " << on_shape_max * 1e3
            << " mm\npass-2 image centres: refinement off rms "
            << doc_off.center_rms_m * 1e3 << " mm max "
            << doc_off.center_max_m * 1e3 << " mm; on rms "
            << doc_on.center_rms_m * 1e3 << " mm max "
            << doc_on.center_max_m * 1e3 << " mm; "
            << r_on.num_trajectory_controls << " controls, " << ms << " ms\n";
  EXPECT_GT(drift_max, 0.08);
  EXPECT_LT(on_rms, drift_rms / 4);
  EXPECT_LT(on_max, drift_max / 4);
  EXPECT_LT(on_shape_rms, drift_shape_rms / 5);
  EXPECT_LT(doc_on.center_rms_m, 0.006);
  EXPECT_GT(doc_off.center_rms_m, 4 * doc_on.center_rms_m);
  EXPECT_LT(std::abs(OffsetError(r_on, o)), 0.003);
  EXPECT_GT(r_on.num_trajectory_controls, 20);
  // Every knot kept; the first pose (the world frame) untouched.
  ASSERT_EQ(r_on.refined_trajectory->size(), scene.localization.size());
  EXPECT_EQ(r_on.refined_trajectory->knots()[0].world_from_cam.translation,
            scene.localization.knots()[0].world_from_cam.translation);
  EXPECT_GT(r_on.max_trajectory_correction_m, 0.05);
}

// Three chains: a break before knot 31, a gap (> max gap) before knot 61,
// and an isolated knot 91 between breaks.
Trajectory ChainedTrajectory() {
  Trajectory trajectory(500'000'000);
  for (int k = 0; k <= 92; ++k) {
    const double t = k * 0.1 + (k >= 61 ? 2.0 : 0.0);
    const Eigen::Quaterniond q(
        Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitZ()));
    trajectory.Add(std::llround(t * 1e9) + 7'000'000'000LL,
                   Rigid3d(q, Eigen::Vector3d(std::cos(0.3 * t), t, 0.1)),
                   k == 31 || k == 91 || k == 92);
  }
  return trajectory;
}

TEST(TrajectoryCorrection, ChainsIntervalsAndApply) {
  const Trajectory trajectory = ChainedTrajectory();
  TrajectoryCorrection correction(&trajectory, 1.0);
  ASSERT_EQ(correction.chains().size(), 3u);
  EXPECT_EQ(correction.chains()[0].span.first_knot, 0u);
  EXPECT_EQ(correction.chains()[0].span.last_knot, 30u);
  EXPECT_EQ(correction.chains()[1].span.first_knot, 31u);
  EXPECT_EQ(correction.chains()[1].span.last_knot, 60u);
  EXPECT_EQ(correction.chains()[2].span.first_knot, 61u);
  EXPECT_EQ(correction.chains()[2].span.last_knot, 90u);
  EXPECT_EQ(correction.chains()[0].num_controls, 4u);  // 3 s: every 1 s.
  const auto rel = [&](int knot) {
    return trajectory.ToRelativeSeconds(trajectory.knots()[knot].timestamp_ns);
  };
  EXPECT_EQ(correction.FindInterval(rel(0)), 0);
  EXPECT_EQ(correction.FindInterval(rel(30)), 2);  // Chain end: last one.
  EXPECT_EQ(correction.FindInterval(rel(30) + 0.05), -1);  // Break span.
  EXPECT_EQ(correction.FindInterval(rel(60) + 1.0), -1);   // In the gap.
  EXPECT_EQ(correction.FindInterval(rel(91)), -1);         // Isolated knot.
  EXPECT_GT(correction.IntervalPathLength(0), 1.0);        // ~1 m/s.

  // Untouched controls: the same trajectory, same breaks and gaps.
  const Trajectory same = correction.Apply();
  ASSERT_EQ(same.size(), trajectory.size());
  for (size_t k = 0; k < trajectory.size(); ++k) {
    const Rigid3d& a = trajectory.knots()[k].world_from_cam;
    const Rigid3d& b = same.knots()[k].world_from_cam;
    EXPECT_LT((a.translation - b.translation).norm(), 1e-12);
    EXPECT_LT(RotationAngleDeg(a.rotation.conjugate() * b.rotation), 1e-9);
    if (k + 1 < trajectory.size()) {
      const double mid = 0.5 * (rel(k) + rel(k + 1));
      EXPECT_EQ(same.FindSegment(mid), trajectory.FindSegment(mid)) << k;
    }
  }

  // A rigid correction of chain 1 moves exactly its knots rigidly.
  const Rigid3d g(Eigen::Quaterniond(Eigen::AngleAxisd(
                      0.05, Eigen::Vector3d(1, 2, 3).normalized())),
                  Eigen::Vector3d(0.3, -0.2, 0.1));
  const TrajectoryCorrection::Chain& chain = correction.chains()[1];
  for (size_t k = 0; k < chain.num_controls; ++k) {
    correction.control(chain.first_control + k) =
        g * correction.OriginalControl(chain.first_control + k);
  }
  const Trajectory moved = correction.Apply();
  for (size_t k = 0; k < trajectory.size(); ++k) {
    const Rigid3d& a = trajectory.knots()[k].world_from_cam;
    const Rigid3d expected = (k >= 31 && k <= 60) ? g * a : a;
    const Rigid3d& b = moved.knots()[k].world_from_cam;
    EXPECT_LT((expected.translation - b.translation).norm(), 1e-9) << k;
    EXPECT_LT(RotationAngleDeg(expected.rotation.conjugate() * b.rotation),
              1e-7)
        << k;
  }
  EXPECT_THROW(TrajectoryCorrection(&trajectory, 0.0), Error);
  EXPECT_THROW(TrajectoryCorrection(nullptr, 1.0), Error);
}

}  // namespace
}  // namespace dual_test
}  // namespace dcslam
