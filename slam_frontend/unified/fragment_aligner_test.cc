#include "slam_frontend/unified/fragment_aligner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace dcslam {
namespace {

// A camera looking down (z down the world's -z) moving along a curve.
Rigid3d DownwardPose(const Eigen::Vector3d& centre, double yaw) {
  const Eigen::Quaterniond down(
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond heading(
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return Rigid3d(heading * down, centre);
}

struct Scene {
  std::map<image_t, Rigid3d> predicted;  // world_from_cam2
  Reconstruction fragment;               // In its own frame.
  Sim3d fragment_from_world;
};

// `curved`: an arc; otherwise a straight pass along x.
Scene MakeScene(int num_images, bool curved, const Sim3d& fragment_from_world) {
  Scene scene;
  scene.fragment_from_world = fragment_from_world;
  Camera camera =
      Camera::CreateFromModelId(1, CameraModelId::kPinhole, 600, 800, 600);
  scene.fragment.cameras[1] = camera;
  for (int i = 0; i < num_images; ++i) {
    const double s = 0.1 * i;
    const Eigen::Vector3d centre =
        curved ? Eigen::Vector3d(2 * std::sin(s), 2 * (1 - std::cos(s)), 1.0)
               : Eigen::Vector3d(s, 0, 1.0);
    const Rigid3d world_from_cam = DownwardPose(centre, curved ? s : 0.0);
    const image_t id = 10 + i;
    scene.predicted[id] = world_from_cam;
    Image image;
    image.image_id = id;
    image.name = "cam2/data/" + std::to_string(id) + ".jpg";
    image.camera_id = 1;
    image.cam_from_world =
        TransformCamFromWorld(fragment_from_world, world_from_cam.Inverse());
    image.points2D.resize(3);
    scene.fragment.images[id] = image;
  }
  return scene;
}

Sim3d SomeFragmentFromWorld() {
  return Sim3d(0.9,
               Eigen::Quaterniond(Eigen::AngleAxisd(
                   0.3, Eigen::Vector3d(0.2, 0.3, 1).normalized())),
               Eigen::Vector3d(0.5, -0.2, 0.1));
}

double RotationDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) * 180.0 / M_PI;
}

TEST(FragmentAligner, RecoversTheSim3OfACurvedFragment) {
  const Scene scene = MakeScene(30, true, SomeFragmentFromWorld());
  const FragmentAlignment a =
      AlignFragment(scene.fragment, scene.predicted, FragmentAlignerOptions());
  EXPECT_EQ(a.method, "sim3");
  EXPECT_EQ(a.num_inliers, 30);
  const Sim3d truth = scene.fragment_from_world.Inverse();
  EXPECT_NEAR(a.world_from_fragment.scale, truth.scale, 1e-9);
  EXPECT_LT(RotationDeg(a.world_from_fragment.rotation, truth.rotation), 1e-6);
  EXPECT_LT((a.world_from_fragment.translation - truth.translation).norm(),
            1e-9);
  EXPECT_GT(a.center_rmse_before_m, 0.1);
  EXPECT_LT(a.center_rmse_m, 1e-9);
  EXPECT_LT(a.rotation_rmse_deg, 1e-6);
}

TEST(FragmentAligner, IgnoresOutlierFramesAndImagesWithoutPrior) {
  Scene scene = MakeScene(30, true, SomeFragmentFromWorld());
  // Three images tracked wrongly (20 cm off), one without a trajectory pose.
  for (image_t id : {12, 20, 31}) {
    Rigid3d world_from_cam = scene.predicted[id];
    world_from_cam.translation += Eigen::Vector3d(0.2, -0.1, 0.05);
    scene.fragment.images[id].cam_from_world = TransformCamFromWorld(
        scene.fragment_from_world, world_from_cam.Inverse());
  }
  scene.predicted.erase(25);
  const FragmentAlignment a =
      AlignFragment(scene.fragment, scene.predicted, FragmentAlignerOptions());
  EXPECT_EQ(a.method, "sim3");
  EXPECT_EQ(a.num_with_prior, 29);
  EXPECT_EQ(a.num_inliers, 26);
  const Sim3d truth = scene.fragment_from_world.Inverse();
  EXPECT_NEAR(a.world_from_fragment.scale, truth.scale, 1e-9);
  EXPECT_LT(RotationDeg(a.world_from_fragment.rotation, truth.rotation), 1e-6);
  EXPECT_LT(a.center_rmse_m, 1e-9);
}

TEST(FragmentAligner, AxisPointsFixTheRollOfAStraightPass) {
  // A straight pass: the centres alone cannot fix the roll about the path,
  // so there is no stable Sim3 and the axis points place it.
  Sim3d fragment_from_world = SomeFragmentFromWorld();
  fragment_from_world.scale = 1.0;
  const Scene scene = MakeScene(20, false, fragment_from_world);
  const FragmentAlignment a =
      AlignFragment(scene.fragment, scene.predicted, FragmentAlignerOptions());
  EXPECT_EQ(a.method, "trajectory");
  const Sim3d truth = fragment_from_world.Inverse();
  EXPECT_NEAR(a.world_from_fragment.scale, 1.0, 1e-12);
  EXPECT_LT(RotationDeg(a.world_from_fragment.rotation, truth.rotation), 1e-6);
  EXPECT_LT(a.center_rmse_m, 1e-9);
  EXPECT_GT(a.rotation_rmse_before_deg, 10);
  EXPECT_LT(a.rotation_rmse_deg, 1e-6);
}

TEST(FragmentAligner, ShortFragmentIsPlacedFromTheTrajectory) {
  const Sim3d offset(
      1.0,
      Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(0.03, 0.02, 0));
  Scene scene = MakeScene(2, true, offset);
  const FragmentAlignment a =
      AlignFragment(scene.fragment, scene.predicted, FragmentAlignerOptions());
  EXPECT_EQ(a.method, "trajectory");
  EXPECT_EQ(a.num_inliers, 2);
  EXPECT_LT(a.center_rmse_m, 1e-9);
  EXPECT_LT(a.rotation_rmse_deg, 1e-6);
}

TEST(FragmentAligner, FragmentWithoutAnyPriorIsUnplaced) {
  const Scene scene = MakeScene(10, true, SomeFragmentFromWorld());
  const FragmentAlignment a =
      AlignFragment(scene.fragment, {}, FragmentAlignerOptions());
  EXPECT_EQ(a.method, "unplaced");
}

TEST(FragmentAligner, RejectsBadOptions) {
  FragmentAlignerOptions options;
  options.min_sim3_images = 2;
  EXPECT_THROW(options.Check(), Error);
  options = FragmentAlignerOptions();
  options.axis_length_fraction = 0;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace dcslam
