// Synthetic two-view scenes for the solver tests: a downward camera 1.5 m
// above the ground (z = 0, world z up), 1280x720, f ~ 900, and a second view
// after a sideways motion. Include only from *_test.cc.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/solvers/two_view.h"

namespace dcslam {
namespace two_view_test {

constexpr double kWidth = 1280;
constexpr double kHeight = 720;

inline TwoViewCamera Camera() { return {900.0, 905.0, 641.3, 358.7}; }

struct SceneOptions {
  int num_points = 1000;
  // Point heights are uniform in [0, relief_m]; 0 is the flat ground.
  double relief_m = 0;
  // Camera 2 centre minus camera 1 centre (world) and its extra rotation in
  // the cam1 frame (angle-axis, degrees).
  Eigen::Vector3d motion_m = Eigen::Vector3d(0.25, 0.06, 0.02);
  Eigen::Vector3d rotation_deg = Eigen::Vector3d(1.5, -2.0, 3.0);
  // Gaussian pixel noise of a match, per coordinate: each view gets
  // noise_px / sqrt(2), so the relative displacement has std noise_px.
  double noise_px = 0;
  // Every round(1 / fraction)-th match gets a random pixel in view 2.
  double outlier_fraction = 0;
  uint64_t seed = 1;
};

struct Scene {
  TwoViewCamera camera;
  Rigid3d cam1_from_world, cam2_from_world, cam2_from_cam1;
  std::vector<Eigen::Vector3d> points_cam1;  // truth
  std::vector<Eigen::Vector2d> points1, points2;
  std::vector<char> is_outlier;
};

inline Eigen::Vector3d DegToRad(const Eigen::Vector3d& v) {
  return v * M_PI / 180.0;
}

inline Eigen::Vector2d ProjectPixel(const TwoViewCamera& c,
                                    const Eigen::Vector3d& p) {
  return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

inline bool InImage(const Eigen::Vector2d& x) {
  return x.x() >= 0 && x.x() < kWidth && x.y() >= 0 && x.y() < kHeight;
}

inline Scene MakeScene(const SceneOptions& options) {
  Scene scene;
  scene.camera = Camera();
  // Looking down (camera z = world -z, camera x = world x), tilted 4 deg.
  Eigen::Matrix3d down;
  down << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Quaterniond world_from_cam1_rot =
      (Eigen::Quaterniond(down) *
       ExpSO3<double>(DegToRad(Eigen::Vector3d(4.0, -2.0, 10.0))))
          .normalized();
  const Rigid3d world_from_cam1(world_from_cam1_rot,
                                Eigen::Vector3d(0.3, -0.2, 1.5));
  const Rigid3d world_from_cam2(
      (world_from_cam1_rot * ExpSO3<double>(DegToRad(options.rotation_deg)))
          .normalized(),
      world_from_cam1.translation + options.motion_m);
  scene.cam1_from_world = world_from_cam1.Inverse();
  scene.cam2_from_world = world_from_cam2.Inverse();
  scene.cam2_from_cam1 = scene.cam2_from_world * world_from_cam1;

  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> u(0, kWidth), v(0, kHeight);
  std::uniform_real_distribution<double> height(0, options.relief_m);
  std::normal_distribution<double> noise(0, 1);
  const TwoViewCamera& c = scene.camera;
  while (static_cast<int>(scene.points1.size()) < options.num_points) {
    const Eigen::Vector2d x1(u(rng), v(rng));
    const Eigen::Vector3d ray_cam =
        Eigen::Vector3d((x1.x() - c.cx) / c.fx, (x1.y() - c.cy) / c.fy, 1);
    const Eigen::Vector3d ray = world_from_cam1.rotation * ray_cam;
    const double h = options.relief_m > 0 ? height(rng) : 0.0;
    const double depth = (h - world_from_cam1.translation.z()) / ray.z();
    const Eigen::Vector3d point = world_from_cam1.translation + depth * ray;
    const Eigen::Vector3d p2 = scene.cam2_from_world * point;
    if (p2.z() <= 0) continue;
    const Eigen::Vector2d x2 = ProjectPixel(c, p2);
    if (!InImage(x2)) continue;
    scene.points_cam1.push_back(scene.cam1_from_world * point);
    scene.points1.push_back(x1);
    scene.points2.push_back(x2);
  }
  const int n = options.num_points;
  scene.is_outlier.assign(n, 0);
  const double view_noise = options.noise_px / std::sqrt(2.0);
  for (int i = 0; i < n; ++i) {
    scene.points1[i] += view_noise * Eigen::Vector2d(noise(rng), noise(rng));
    scene.points2[i] += view_noise * Eigen::Vector2d(noise(rng), noise(rng));
  }
  if (options.outlier_fraction > 0) {
    const int step =
        static_cast<int>(std::lround(1.0 / options.outlier_fraction));
    for (int i = 0; i < n; i += step) {
      scene.points2[i] = Eigen::Vector2d(u(rng), v(rng));
      scene.is_outlier[i] = 1;
    }
  }
  return scene;
}

struct Accuracy {
  double rotation_deg = 0;
  double translation_deg = 0;
  double median_point_error = 0;  // relative, after a robust scale
  double max_point_error = 0;
  int num_compared = 0;
};

// Compares a successful result with the truth (points where triangulated).
inline Accuracy Evaluate(const Scene& scene, const TwoViewResult& result) {
  Accuracy a;
  a.rotation_deg = RotationAngleDeg(result.cam2_from_cam1.rotation *
                                    scene.cam2_from_cam1.rotation.inverse());
  const Eigen::Vector3d t = result.cam2_from_cam1.translation;
  const Eigen::Vector3d t_true = scene.cam2_from_cam1.translation;
  a.translation_deg =
      std::atan2(t.cross(t_true).norm(), t.dot(t_true)) * 180.0 / M_PI;
  // Robust scale (median distance ratio): a few far, low-parallax points
  // would dominate a least-squares scale.
  std::vector<double> ratios;
  for (size_t i = 0; i < result.points.size(); ++i) {
    if (!result.triangulated[i]) continue;
    ratios.push_back(scene.points_cam1[i].norm() / result.points[i].norm());
  }
  if (ratios.empty()) return a;
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2,
                   ratios.end());
  const double scale = ratios[ratios.size() / 2];
  std::vector<double> errors;
  for (size_t i = 0; i < result.points.size(); ++i) {
    if (!result.triangulated[i]) continue;
    errors.push_back((scale * result.points[i] - scene.points_cam1[i]).norm() /
                     scene.points_cam1[i].norm());
  }
  std::sort(errors.begin(), errors.end());
  a.num_compared = static_cast<int>(errors.size());
  a.median_point_error = errors[errors.size() / 2];
  a.max_point_error = errors.back();
  return a;
}

}  // namespace two_view_test
}  // namespace dcslam
