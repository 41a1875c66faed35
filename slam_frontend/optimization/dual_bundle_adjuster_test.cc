#include "slam_frontend/optimization/dual_bundle_adjuster.h"

#include <gtest/gtest.h>

#include "colmap_ext/util/timer.h"
#include "slam_frontend/optimization/dual_bundle_adjuster_test_scene.h"

namespace dcslam {
namespace dual_test {
namespace {

TEST(DualBundleAdjuster, RecoversOffsetExtrinsicsAndPoses) {
  SceneOptions o;
  o.gap_start_s = 6.0;  // A tracking loss in pass 1.
  o.gap_end_s = 7.0;
  Scene scene = MakeScene(o);
  const DualBundleInput input = MakeInput(scene, o, 0.3, 0.02, 1.0);
  const std::set<std::pair<image_t, point2D_t>> linked_before =
      LinkedObservations(scene.model);
  // A wrong k1, refined. (Not the focal length: a downward camera moving
  // over the ground is a critical configuration for it, see the options.)
  const std::vector<double> true_params = scene.model.cameras.at(1).params;
  std::vector<double>& params = scene.model.cameras.at(1).params;
  params[4] += 0.01;
  DualBundleAdjusterOptions options;
  options.refine_extra_params = true;
  const Timer timer;
  const DualBundleResult r = AdjustDualBundle(input, options, &scene.model);
  const double ms = timer.ElapsedMs();

  const Rigid3d dl_error = scene.cam0_from_cam2.Inverse() * r.cam0_from_cam2;
  const PoseErrors pose = ImageErrors(scene, scene.model);
  std::cout << scene.model.images.size() << " images, "
            << scene.model.points3D.size() << " points, "
            << scene.localization.size() << " knots, " << ms << " ms\n"
            << "offset error " << OffsetError(r, o) * 1e3 << " ms, T_dl "
            << dl_error.translation.norm() * 1e3 << " mm / "
            << RotationAngleDeg(dl_error.rotation) << " deg, centres rms "
            << pose.center_rms_m * 1e3 << " mm max " << pose.center_max_m * 1e3
            << " mm, rotation rms " << pose.rotation_rms_deg << " deg\n";
  EXPECT_LT(std::abs(OffsetError(r, o)), 0.002);
  EXPECT_LT(dl_error.translation.norm(), 0.01);
  EXPECT_LT(RotationAngleDeg(dl_error.rotation), 0.3);
  EXPECT_LT(pose.center_rms_m, 0.003);
  EXPECT_LT(pose.center_max_m, 0.006);
  EXPECT_LT(pose.rotation_rms_deg, 0.2);
  EXPECT_LT(r.after.reprojection_rmse_px, 0.8);
  EXPECT_LT(r.after.reprojection_max_px, options.max_reprojection_error_px);
  EXPECT_LT(r.final_cost, r.initial_cost);
  std::cout << "k1 error " << params[4] - true_params[4] << " (was 0.01)\n";
  EXPECT_NEAR(params[4], true_params[4], 2e-3);
  for (const int i : {0, 1, 2, 3}) EXPECT_EQ(params[i], true_params[i]);

  // Times: t_i = t_doc + offset + delta_i, close to the truth.
  double time_rms = 0;
  for (const auto& [id, t] : r.localization_times_ns) {
    const double e = (t - scene.true_time_ns.at(id)) * 1e-9;
    time_rms += e * e;
  }
  time_rms = std::sqrt(time_rms / r.localization_times_ns.size());
  std::cout << "t_i rms error " << time_rms * 1e3 << " ms (jitter sigma "
            << o.time_jitter_s * 1e3 << " ms)\n";
  EXPECT_LT(time_rms, 0.004);

  // Images in the tracking gap have no constraint and are reported.
  ASSERT_FALSE(scene.in_gap.empty());
  for (const image_t id : r.images_without_pose_constraint) {
    EXPECT_TRUE(std::count(scene.in_gap.begin(), scene.in_gap.end(), id)) << id;
  }
  EXPECT_GE(r.images_without_pose_constraint.size() + 2, scene.in_gap.size());

  // Outliers are unlinked; almost all inliers stay.
  const std::set<std::pair<image_t, point2D_t>> linked =
      LinkedObservations(scene.model);
  int64_t outliers_before = 0, outliers_left = 0, inliers = 0, inliers_left = 0;
  for (const auto& obs : linked_before) {
    const bool outlier = scene.outliers.count(obs) > 0;
    outliers_before += outlier;
    outliers_left += outlier && linked.count(obs);
    inliers += !outlier;
    inliers_left += !outlier && linked.count(obs);
  }
  std::cout << outliers_before << " outliers, " << outliers_left << " left; "
            << inliers_left << " of " << inliers << " inliers kept\n";
  // Left: a few outliers along the epipolar line of two-view points.
  EXPECT_GT(outliers_before, 50);
  EXPECT_LT(outliers_left, 0.1 * outliers_before);
  EXPECT_GT(inliers_left, 0.99 * inliers);
  EXPECT_GT(r.observations_removed_per_round.at(0), 0);
  scene.model.Validate();
}

// A smaller survey for the option and determinism tests.
SceneOptions SmallScene() {
  SceneOptions o;
  o.pass_length_m = 3.0;
  o.points_per_m2 = 150.0;
  return o;
}

TEST(DualBundleAdjuster, HoldsBlocksConstant) {
  const SceneOptions o = SmallScene();
  Scene scene = MakeScene(o);
  const Camera camera_before = scene.model.cameras.at(1);
  const DualBundleInput input = MakeInput(scene, o, 0.01, 0.005, 0.3);
  DualBundleAdjusterOptions options;
  options.refine_time_offset = false;
  options.refine_image_times = false;
  options.refine_extrinsics = false;
  options.refine_focal_length = false;
  options.refine_extra_params = false;
  const DualBundleResult r = AdjustDualBundle(input, options, &scene.model);
  EXPECT_EQ(r.time_offset_ns, input.time_offset_prior_ns);
  EXPECT_EQ(r.cam0_from_cam2.translation,
            input.cam0_from_cam2_prior.translation);
  EXPECT_LT((r.cam0_from_cam2.rotation.coeffs() -
             input.cam0_from_cam2_prior.rotation.normalized().coeffs())
                .norm(),
            1e-15);
  for (const auto& [id, correction] : r.image_time_corrections_s) {
    EXPECT_EQ(correction, 0.0) << id;
    EXPECT_EQ(r.localization_times_ns.at(id),
              scene.timestamps_ns.at(id) + input.time_offset_prior_ns);
  }
  EXPECT_EQ(scene.model.cameras.at(1).params, camera_before.params);
  // Poses and points were still refined.
  EXPECT_LT(r.after.reprojection_rmse_px, 1.5);
  EXPECT_LT(r.final_cost, 0.01 * r.initial_cost);

  // Focal length only (SubsetManifold): principal point and distortion
  // stay bit-exact while fx, fy move.
  Scene focal = MakeScene(o);
  Camera& camera = focal.model.cameras.at(1);
  camera.params[0] *= 1.003;
  camera.params[1] *= 1.003;
  const std::vector<double> start = camera.params;
  options = DualBundleAdjusterOptions();
  options.refine_focal_length = true;
  AdjustDualBundle(MakeInput(focal, o, 0.01, 0.005, 0.3), options,
                   &focal.model);
  const std::vector<double>& params = focal.model.cameras.at(1).params;
  EXPECT_NE(params[0], start[0]);
  EXPECT_NE(params[1], start[1]);
  for (size_t i = 2; i < params.size(); ++i) {
    EXPECT_EQ(params[i], start[i]) << i;
  }
}

// A point 30 m beyond the ground, seen by two neighbouring images: its
// rays are nearly parallel (< 1 deg), nothing holds its depth, and the filter deletes
// it (COLMAP's minimum triangulation angle) while ground points stay.
TEST(DualBundleAdjuster, DeletesPointsWithoutParallax) {
  const SceneOptions o = SmallScene();
  Scene scene = MakeScene(o);
  Reconstruction& model = scene.model;
  auto it = model.images.begin();
  Image& image1 = it->second;
  Image& image2 = (++it)->second;
  const Eigen::Vector3d far =
      image1.ProjectionCenter() +
      30.0 * (image1.cam_from_world.rotation.inverse() *
                Eigen::Vector3d(0.05, 0.02, 1.0).normalized());
  const Camera& camera = model.cameras.at(image1.camera_id);
  std::vector<TrackElement> track;
  for (Image* image : {&image1, &image2}) {
    Point2D p;
    p.xy = camera.ImgFromCam(image->cam_from_world * far);
    image->points2D.push_back(p);
    track.push_back({image->image_id,
                     static_cast<point2D_t>(image->points2D.size() - 1)});
  }
  const point3D_t far_id = model.AddPoint3D(far, track);
  const size_t num_points = model.points3D.size();
  Reconstruction unfiltered = model;
  DualBundleAdjusterOptions options;
  options.min_triangulation_angle_deg = 0;
  AdjustDualBundle(MakeInput(scene, o, 0.01, 0.005, 0.3), options,
                   &unfiltered);
  EXPECT_EQ(unfiltered.points3D.count(far_id), 1u);
  AdjustDualBundle(MakeInput(scene, o, 0.01, 0.005, 0.3),
                   DualBundleAdjusterOptions(), &model);
  EXPECT_EQ(model.points3D.count(far_id), 0u);
  EXPECT_GT(model.points3D.size(), 0.95 * num_points);
  model.Validate();
}

TEST(DualBundleAdjuster, Deterministic) {
  const SceneOptions o = SmallScene();
  Scene a = MakeScene(o);
  Scene b = MakeScene(o);
  DualBundleAdjusterOptions options;
  options.refine_trajectory = true;
  const DualBundleResult ra =
      AdjustDualBundle(MakeInput(a, o, 0.1, 0.01, 0.5), options, &a.model);
  const DualBundleResult rb =
      AdjustDualBundle(MakeInput(b, o, 0.1, 0.01, 0.5), options, &b.model);
  EXPECT_EQ(ra.time_offset_ns, rb.time_offset_ns);
  EXPECT_EQ(ra.cam0_from_cam2.rotation.coeffs(),
            rb.cam0_from_cam2.rotation.coeffs());
  EXPECT_EQ(ra.cam0_from_cam2.translation, rb.cam0_from_cam2.translation);
  EXPECT_EQ(ra.localization_times_ns, rb.localization_times_ns);
  EXPECT_EQ(ra.final_cost, rb.final_cost);
  EXPECT_EQ(ra.num_iterations, rb.num_iterations);
  ASSERT_EQ(a.model.points3D.size(), b.model.points3D.size());
  for (const auto& [id, image] : a.model.images) {
    EXPECT_EQ(image.cam_from_world.translation,
              b.model.images.at(id).cam_from_world.translation);
  }
  for (size_t k = 0; k < ra.refined_trajectory->size(); ++k) {
    EXPECT_EQ(ra.refined_trajectory->knots()[k].world_from_cam.translation,
              rb.refined_trajectory->knots()[k].world_from_cam.translation);
  }
}

TEST(DualBundleAdjuster, BadInputThrows) {
  SceneOptions o = SmallScene();
  o.pass_length_m = 2.0;
  o.num_passes = 1;
  const Scene scene = MakeScene(o);
  const DualBundleInput good = MakeInput(scene, o, 0.0, 0.0, 0.0);
  const DualBundleAdjusterOptions options;
  const auto run =
      [&](const DualBundleInput& input, const DualBundleAdjusterOptions& opts,
          Reconstruction model) { AdjustDualBundle(input, opts, &model); };
  EXPECT_NO_THROW(run(good, options, scene.model));
  EXPECT_THROW(AdjustDualBundle(good, options, nullptr), Error);
  EXPECT_THROW(run(good, options, Reconstruction()), Error);
  DualBundleInput input = good;
  input.image_timestamps_ns.erase(input.image_timestamps_ns.begin());
  EXPECT_THROW(run(input, options, scene.model), Error);
  input = good;
  input.localization = nullptr;
  EXPECT_THROW(run(input, options, scene.model), Error);
  input = good;
  input.extrinsic_sigma_m = -0.01;
  EXPECT_THROW(run(input, options, scene.model), Error);
  input = good;
  input.time_offset_sigma_s = 0.0;
  EXPECT_THROW(run(input, options, scene.model), Error);
  input = good;
  input.time_offset_prior_ns += 1'000'000'000'000LL;  // No image inside.
  EXPECT_THROW(run(input, options, scene.model), Error);
  Reconstruction model = scene.model;
  model.images.begin()->second.camera_id = 99;  // Unknown camera.
  EXPECT_THROW(run(good, options, model), Error);
  model = scene.model;
  model.cameras.at(1).params.pop_back();  // Wrong parameter count.
  EXPECT_THROW(run(good, options, model), Error);
  DualBundleAdjusterOptions bad = options;
  bad.pose_sigma_m = -1;
  EXPECT_THROW(run(good, bad, scene.model), Error);
  bad = options;
  bad.trajectory_control_interval_s = 0;
  EXPECT_THROW(run(good, bad, scene.model), Error);
  bad = options;
  bad.num_threads = 0;
  EXPECT_THROW(run(good, bad, scene.model), Error);
}

// The size the brief asks to time (run with --gtest_also_run_disabled_tests):
// ~250 images, ~20k points, ~3800 knots at 60 Hz.
TEST(DualBundleAdjuster, DISABLED_RealisticSizeTiming) {
  SceneOptions o;
  o.num_passes = 4;
  o.pass_length_m = 9.0;
  o.loc_rate_hz = 60.0;
  o.points_per_m2 = 900.0;
  for (const bool refine : {false, true}) {
    Scene scene = MakeScene(o);
    DualBundleAdjusterOptions options;
    options.refine_trajectory = refine;
    const DualBundleResult r = AdjustDualBundle(
        MakeInput(scene, o, 0.3, 0.02, 1.0), options, &scene.model);
    const PoseErrors pose = ImageErrors(scene, scene.model);
    std::cout << "refine_trajectory " << refine << ": "
              << scene.model.images.size() << " images, "
              << scene.model.points3D.size() << " points, "
              << r.after.num_observations << " observations, "
              << scene.localization.size() << " knots, "
              << r.num_trajectory_controls << " controls; " << r.num_solves
              << " solves, " << r.num_iterations << " iterations, "
              << r.linear_solver << "; setup " << r.setup_ms << " ms, solve "
              << r.solve_ms << " ms, filter " << r.filter_ms << " ms, total "
              << r.total_ms << " ms; offset error " << OffsetError(r, o) * 1e3
              << " ms, centres rms " << pose.center_rms_m * 1e3 << " mm\n";
  }
}

}  // namespace
}  // namespace dual_test
}  // namespace dcslam
