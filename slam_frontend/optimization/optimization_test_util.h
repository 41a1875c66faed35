// Synthetic stereo scenes for the optimizer tests (include only from tests):
// a forward-looking camera pitched down over a ground-like surface, moving
// forward, with exact observations plus optional pixel noise.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/optimization/bundle_adjuster.h"
#include "slam_frontend/optimization/stereo_camera.h"

namespace dcslam {
namespace testing_util {

constexpr double kWidth = 752, kHeight = 480;

inline StereoCamera TestCamera(double baseline_m = 0.12) {
  StereoCamera camera;
  camera.fx = 450;
  camera.fy = 452;
  camera.cx = 376.5;
  camera.cy = 240.5;
  camera.baseline_m = baseline_m;
  return camera;
}

struct SceneOptions {
  int num_poses = 5;
  int num_points = 1000;
  double step_m = 0.4;          // forward motion per pose
  int max_views_per_point = 0;  // 0 = all views that see the point
  bool stereo = true;
  uint64_t seed = 1;
};

struct Scene {
  StereoCamera camera;
  std::vector<Rigid3d> cam_from_world;
  std::vector<Eigen::Vector3d> points;
  std::vector<BundleProblem::Obs> observations;  // exact
};

inline Rigid3d CamFromWorldAt(double forward_m, double yaw_rad) {
  // World: x right, y down (towards the ground), z forward. The camera is
  // pitched 15 deg down and 1.2 m above the ground plane y = 1.2.
  const Eigen::Quaterniond world_from_cam_rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY())) *
      Eigen::Quaterniond(
          Eigen::AngleAxisd(-15.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  const Rigid3d world_from_cam(
      world_from_cam_rotation,
      Eigen::Vector3d(0.1 * std::sin(forward_m), 0.0, forward_m));
  return world_from_cam.Inverse();
}

// True and sets *obs if pose sees point (in the image, in front, and for
// stereo also in the right image).
inline bool Project(const StereoCamera& camera, const Rigid3d& cam_from_world,
                    const Eigen::Vector3d& point, bool stereo,
                    Observation* obs) {
  const Eigen::Vector3d p = cam_from_world * point;
  if (p.z() < 0.5) return false;
  const double u = camera.fx * p.x() / p.z() + camera.cx;
  const double v = camera.fy * p.y() / p.z() + camera.cy;
  const double u_right = u - camera.FocalBaseline() / p.z();
  if (u < 0 || u > kWidth || v < 0 || v > kHeight) return false;
  if (stereo && u_right < 0) return false;
  obs->uv = Eigen::Vector2d(u, v);
  obs->u_right = stereo ? u_right : -1.0;
  return true;
}

inline Scene MakeScene(const SceneOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Scene scene;
  scene.camera = TestCamera(options.stereo ? 0.12 : 0.0);
  for (int i = 0; i < options.num_poses; ++i) {
    scene.cam_from_world.push_back(
        CamFromWorldAt(options.step_m * i, 0.03 * std::sin(0.7 * i)));
  }
  const double z_max = 20.0 + options.step_m * options.num_poses;
  while (static_cast<int>(scene.points.size()) < options.num_points) {
    const double z = 1.0 + (z_max - 1.0) * uniform(rng);
    const double x = (uniform(rng) - 0.5) * 1.2 * z;
    // Ground with gentle undulation plus vegetation up to 0.3 m.
    const double y =
        1.2 + 0.1 * std::sin(0.5 * x) * std::cos(0.3 * z) - 0.3 * uniform(rng);
    const Eigen::Vector3d point(x, y, z);
    std::vector<BundleProblem::Obs> views;
    for (int i = 0; i < options.num_poses; ++i) {
      BundleProblem::Obs o;
      o.pose = i;
      o.point = static_cast<uint32_t>(scene.points.size());
      const int octave = static_cast<int>(uniform(rng) * 4.0);
      o.obs.inv_sigma2 = 1.0 / std::pow(1.44, octave);
      if (Project(scene.camera, scene.cam_from_world[i], point, options.stereo,
                  &o.obs)) {
        views.push_back(o);
      }
    }
    if (views.empty()) continue;
    std::shuffle(views.begin(), views.end(), rng);
    if (options.max_views_per_point > 0 &&
        static_cast<int>(views.size()) > options.max_views_per_point) {
      views.resize(options.max_views_per_point);
    }
    scene.points.push_back(point);
    scene.observations.insert(scene.observations.end(), views.begin(),
                              views.end());
  }
  return scene;
}

// Adds Gaussian noise of sigma_px * octave scale (so chi2 is distributed
// with 2 / 3 dof) to every measured coordinate.
inline void AddNoise(double sigma_px, Observation* obs, std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const double sigma = sigma_px / std::sqrt(obs->inv_sigma2);
  obs->uv += sigma * Eigen::Vector2d(normal(*rng), normal(*rng));
  if (obs->IsStereo()) obs->u_right += sigma * normal(*rng);
}

inline Rigid3d Perturb(const Rigid3d& pose, double translation_m,
                       double rotation_deg, std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d axis =
      Eigen::Vector3d(normal(*rng), normal(*rng), normal(*rng)).normalized();
  const Eigen::Vector3d dir =
      Eigen::Vector3d(normal(*rng), normal(*rng), normal(*rng)).normalized();
  const Eigen::Quaterniond dq(
      Eigen::AngleAxisd(rotation_deg * M_PI / 180.0, axis));
  return Rigid3d((dq * pose.rotation).normalized(),
                 pose.translation + translation_m * dir);
}

// Camera-centre distance (m) and rotation difference (deg) of two poses.
inline double PositionError(const Rigid3d& a, const Rigid3d& b) {
  return (a.Inverse().translation - b.Inverse().translation).norm();
}
inline double RotationErrorDeg(const Rigid3d& a, const Rigid3d& b) {
  return RotationAngleDeg(a.rotation * b.rotation.conjugate());
}

}  // namespace testing_util
}  // namespace dcslam
