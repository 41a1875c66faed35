// A synthetic dual-camera survey for the dual bundle adjuster tests
// (include only from *_test.cc): a lawnmower path with U-turns, varying
// speed and gait sway, a forward localization camera (cam0) with exact
// trajectory knots, a downward OPENCV documentation camera (cam2) on its own
// clock with jitter, textured ground, pixel noise and outliers, optional
// stereo drift and tracking gaps.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/dual_bundle_adjuster.h"

namespace dcslam {
namespace dual_test {

constexpr double kDeg = M_PI / 180.0;

struct SceneOptions {
  int num_passes = 2;
  double pass_length_m = 8.0;
  double lane_m = 0.5;
  double loc_rate_hz = 30.0;
  double doc_rate_hz = 4.0;
  double speed_mps = 0.6;
  double points_per_m2 = 250.0;
  double pixel_noise = 0.5;
  double outlier_fraction = 0.01;
  double time_offset_s = 0.2;  // doc time + offset (+ jitter) = loc. time.
  double time_jitter_s = 0.003;
  // Stereo drift injected into the given trajectory after drift_start_s.
  double drift_start_s = 0.0;
  double drift_yaw_deg_per_m = 0.0;
  double drift_scale = 0.0;
  double drift_z_per_m = 0.0;
  // Localization knots removed in [gap_start_s, gap_end_s) (tracking loss).
  double gap_start_s = -1, gap_end_s = -1;
  uint64_t seed = 7;
};

struct Scene {
  Trajectory truth;         // True localization trajectory.
  Trajectory localization;  // Given to the adjuster (drift, gap).
  Rigid3d walker_from_cam0;
  Rigid3d cam0_from_cam2;
  Reconstruction model;  // Initial: perturbed poses and points.
  std::map<image_t, int64_t> timestamps_ns;
  std::map<image_t, Rigid3d> true_cam_from_world;
  std::map<image_t, int64_t> true_time_ns;
  std::map<image_t, int> pass;
  std::set<std::pair<image_t, point2D_t>> outliers;
  std::vector<image_t> in_gap;
  double pass2_start_s = 0;
};

struct WalkerState {
  Eigen::Vector2d xy;
  double heading;
};

inline WalkerState PathAt(const SceneOptions& o, double s) {
  const double r = o.lane_m / 2;
  const double period = o.pass_length_m + M_PI * r;
  const int j = std::min(static_cast<int>(s / period), o.num_passes - 1);
  const double u = s - j * period;
  const bool even = j % 2 == 0;
  const double y0 = j * o.lane_m;
  const double h0 = even ? 0.0 : M_PI;
  if (u <= o.pass_length_m || j == o.num_passes - 1) {
    return {{even ? u : o.pass_length_m - u, y0}, h0};
  }
  const double d = even ? 1.0 : -1.0;  // Left turn on even passes.
  const Eigen::Vector2d start(even ? o.pass_length_m : 0.0, y0);
  const Eigen::Vector2d center =
      start + d * r * Eigen::Vector2d(-std::sin(h0), std::cos(h0));
  const double h = h0 + d * (u - o.pass_length_m) / r;
  return {center - d * r * Eigen::Vector2d(-std::sin(h), std::cos(h)), h};
}

inline double PathLength(const SceneOptions& o) {
  return o.num_passes * o.pass_length_m +
         (o.num_passes - 1) * M_PI * o.lane_m / 2;
}

// Arc length at t: speed v (1 + 0.35 sin(w t)), w = 2 pi / 6 s.
inline double ArcLength(const SceneOptions& o, double t) {
  const double w = 2 * M_PI / 6.0;
  return o.speed_mps * (t + 0.35 / w * (1 - std::cos(w * t)));
}

inline Rigid3d WorldFromWalker(const SceneOptions& o, double t) {
  const WalkerState w = PathAt(o, ArcLength(o, t));
  const double gait = 2 * M_PI * 1.6 * t;
  const Eigen::Quaterniond q(
      Eigen::AngleAxisd(w.heading + 1.0 * kDeg * std::sin(2.5 * t),
                        Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(1.5 * kDeg * std::sin(gait), Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(2.0 * kDeg * std::sin(gait + 0.7),
                        Eigen::Vector3d::UnitX()));
  return Rigid3d(
      q, Eigen::Vector3d(w.xy.x(), w.xy.y(), 0.8 + 0.01 * std::sin(gait)));
}

inline Rigid3d FromColumns(const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                           const Eigen::Vector3d& z, const Eigen::Vector3d& t) {
  Eigen::Matrix3d r;
  r << x, y, z;
  return Rigid3d(Eigen::Quaterniond(r), t);
}

inline double GroundHeight(const Eigen::Vector2d& xy) {
  return 0.03 * std::sin(1.3 * xy.x()) * std::cos(2.1 * xy.y());
}

inline Camera DocCamera() {
  Camera camera = Camera::CreateFromModelName(1, "OPENCV", 1100, 1600, 1000);
  camera.params = {1100, 1100.4, 803, 498, -0.08, 0.02, 4e-4, -2.5e-4};
  return camera;
}

inline Rigid3d Perturb(const Rigid3d& pose, double sigma_rad, double sigma_m,
                       std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(n(*rng), n(*rng), n(*rng));
  const Eigen::Vector3d t(n(*rng), n(*rng), n(*rng));
  return Rigid3d((ExpSO3<double>(sigma_rad * w) * pose.rotation).normalized(),
                 pose.translation + sigma_m * t);
}

// Stereo-like drift from t0 on: each knot-to-knot motion rotated by a yaw
// bias growing with path length, scaled, and climbing.
inline Trajectory Drifted(const Trajectory& truth, double t0_s,
                          const SceneOptions& o) {
  Trajectory out(truth.max_gap_ns());
  const std::vector<TimedPose>& knots = truth.knots();
  double yaw = 0.0;
  Eigen::Vector3d p;
  for (size_t k = 0; k < knots.size(); ++k) {
    const Rigid3d& x = knots[k].world_from_cam;
    if (k == 0 || truth.ToRelativeSeconds(knots[k].timestamp_ns) <= t0_s) {
      p = x.translation;
      out.Add(knots[k].timestamp_ns, x);
      continue;
    }
    const Eigen::Vector3d step =
        x.translation - knots[k - 1].world_from_cam.translation;
    const Eigen::AngleAxisd rz(yaw, Eigen::Vector3d::UnitZ());
    p += (1.0 + o.drift_scale) * (rz * step) +
         Eigen::Vector3d(0, 0, o.drift_z_per_m * step.norm());
    yaw += o.drift_yaw_deg_per_m * kDeg * step.norm();
    out.Add(knots[k].timestamp_ns,
            Rigid3d(Eigen::Quaterniond(rz) * x.rotation, p));
  }
  return out;
}

inline Scene MakeScene(const SceneOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Scene scene;
  // Walker frame: x forward, y left, z up; cameras: x right, y down.
  Rigid3d walker_from_cam0 =
      FromColumns({0, -1, 0}, {0, 0, -1}, {1, 0, 0}, {0, 0, 0});
  walker_from_cam0.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(
                                  25 * kDeg, Eigen::Vector3d::UnitY())) *
                              walker_from_cam0.rotation;
  Rigid3d walker_from_cam2 =
      FromColumns({0, -1, 0}, {-1, 0, 0}, {0, 0, -1}, {0.2, 0.0, -0.25});
  walker_from_cam2.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(
          1.5 * kDeg, Eigen::Vector3d(1, -0.5, 0.8).normalized())) *
      walker_from_cam2.rotation;
  scene.walker_from_cam0 = walker_from_cam0;
  scene.cam0_from_cam2 = walker_from_cam0.Inverse() * walker_from_cam2;

  const int64_t t0_ns = 5'000'000'000;
  const double length = PathLength(o);
  scene.truth = Trajectory(o.gap_start_s >= 0 ? 200'000'000 : 0);
  double duration = 0;
  for (int k = 0;; ++k) {
    const double t = k / o.loc_rate_hz;
    if (ArcLength(o, t) > length) break;
    duration = t;
    if (t >= o.gap_start_s && t < o.gap_end_s) continue;
    scene.truth.Add(t0_ns + std::llround(t * 1e9),
                    WorldFromWalker(o, t) * walker_from_cam0);
  }
  const double period = o.pass_length_m + M_PI * o.lane_m / 2;
  for (double t = 0; ArcLength(o, t) < period; t += 0.01)
    scene.pass2_start_s = t;
  scene.localization = Drifted(scene.truth, o.drift_start_s, o);

  // Ground points.
  std::vector<Eigen::Vector3d> points;
  const double x0 = -0.8, x1 = o.pass_length_m + 0.8;
  const double y0 = -0.8, y1 = (o.num_passes - 1) * o.lane_m + 0.8;
  const int num_points =
      static_cast<int>(o.points_per_m2 * (x1 - x0) * (y1 - y0));
  for (int i = 0; i < num_points; ++i) {
    const Eigen::Vector2d xy(x0 + (x1 - x0) * uniform(rng),
                             y0 + (y1 - y0) * uniform(rng));
    points.emplace_back(xy.x(), xy.y(), GroundHeight(xy));
  }

  // Documentation images and observations.
  const Camera camera = DocCamera();
  scene.model.cameras[camera.camera_id] = camera;
  std::vector<std::vector<TrackElement>> tracks(points.size());
  image_t id = 1;
  for (double t_doc = 0.013; t_doc + o.time_offset_s < duration - 0.05;
       t_doc += 1.0 / o.doc_rate_hz, ++id) {
    const double jitter = o.time_jitter_s * std::clamp(normal(rng), -3.0, 3.0);
    const double t_true = std::max(0.0, t_doc + o.time_offset_s + jitter);
    const int64_t t_true_ns = t0_ns + std::llround(t_true * 1e9);
    const Rigid3d world_from_cam2 =
        WorldFromWalker(o, t_true) * walker_from_cam2;
    Image image;
    image.image_id = id;
    image.name = "doc_" + std::to_string(id) + ".jpg";
    image.camera_id = camera.camera_id;
    image.cam_from_world = world_from_cam2.Inverse();
    for (size_t j = 0; j < points.size(); ++j) {
      const Eigen::Vector3d p = image.cam_from_world * points[j];
      if (p.z() < 0.1) continue;
      Eigen::Vector2d xy = camera.ImgFromCam(p);
      if (xy.x() < 0 || xy.y() < 0 || xy.x() > 1600 || xy.y() > 1000) continue;
      xy += o.pixel_noise * Eigen::Vector2d(normal(rng), normal(rng));
      const point2D_t idx = static_cast<point2D_t>(image.points2D.size());
      if (uniform(rng) < o.outlier_fraction) {
        const double angle = 2 * M_PI * uniform(rng);
        xy += (15 + 25 * uniform(rng)) *
              Eigen::Vector2d(std::cos(angle), std::sin(angle));
        scene.outliers.insert({id, idx});
      }
      image.points2D.push_back(Point2D{xy, kInvalidPoint3DId});
      tracks[j].push_back({id, idx});
    }
    scene.true_cam_from_world[id] = image.cam_from_world;
    scene.true_time_ns[id] = t_true_ns;
    scene.timestamps_ns[id] =
        t0_ns + std::llround(t_doc * 1e9) + 1'000'000'000'000LL;
    scene.pass[id] = t_true < scene.pass2_start_s ? 1 : 2;
    if (t_true >= o.gap_start_s - 0.05 && t_true < o.gap_end_s + 0.05) {
      scene.in_gap.push_back(id);
    }
    // About the camera centre (world_from_cam), not the world origin.
    image.cam_from_world =
        Perturb(world_from_cam2, 0.3 * kDeg, 0.005, &rng).Inverse();
    scene.model.images[id] = image;
  }
  for (size_t j = 0; j < points.size(); ++j) {
    if (tracks[j].size() < 2) continue;
    const Eigen::Vector3d noise(normal(rng), normal(rng), normal(rng));
    scene.model.AddPoint3D(points[j] + 0.005 * noise, tracks[j]);
  }
  return scene;
}

// Doc clock is 1000 s behind the scene clock, so the prior offset is large.
constexpr int64_t kClockShiftNs = -1'000'000'000'000LL;

// Priors off by offset_error_s, and T_dl by extrinsic_error_m horizontally
// in the walker frame (the vertical is nearly unobservable when the rig
// only yaws: a vertical shift of the whole documentation map is the same)
// and extrinsic_error_deg about a generic axis.
inline DualBundleInput MakeInput(const Scene& scene, const SceneOptions& o,
                                 double offset_error_s,
                                 double extrinsic_error_m,
                                 double extrinsic_error_deg) {
  DualBundleInput input;
  input.localization = &scene.localization;
  input.image_timestamps_ns = scene.timestamps_ns;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.6, -0.3, 0.74).normalized();
  const Eigen::Vector3d shift_walker(0.6, -0.8, 0.0);
  input.cam0_from_cam2_prior = Rigid3d(
      scene.cam0_from_cam2.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                          extrinsic_error_deg * kDeg, axis)),
      scene.cam0_from_cam2.translation +
          extrinsic_error_m *
              (scene.walker_from_cam0.rotation.conjugate() * shift_walker));
  input.extrinsic_sigma_m = 0.05;
  input.extrinsic_sigma_deg = 3.0;
  input.time_offset_prior_ns =
      kClockShiftNs + std::llround((o.time_offset_s + offset_error_s) * 1e9);
  input.time_offset_sigma_s = 0.5;
  return input;
}

struct PoseErrors {
  double center_rms_m = 0, center_max_m = 0, rotation_rms_deg = 0;
};

inline PoseErrors ImageErrors(const Scene& scene, const Reconstruction& model,
                              int pass = 0) {
  PoseErrors e;
  int n = 0;
  for (const auto& [id, image] : model.images) {
    if (pass != 0 && scene.pass.at(id) != pass) continue;
    const Rigid3d& truth = scene.true_cam_from_world.at(id);
    const double d =
        (image.ProjectionCenter() - truth.Inverse().translation).norm();
    const double a = RotationAngleDeg(image.cam_from_world.rotation *
                                      truth.rotation.conjugate());
    e.center_rms_m += d * d;
    e.center_max_m = std::max(e.center_max_m, d);
    e.rotation_rms_deg += a * a;
    ++n;
  }
  e.center_rms_m = std::sqrt(e.center_rms_m / n);
  e.rotation_rms_deg = std::sqrt(e.rotation_rms_deg / n);
  return e;
}

// RMS / max knot position error of `trajectory` against the truth, as is
// or after the best rigid alignment (the shape error, ATE-style).
inline std::pair<double, double> TrajectoryError(const Trajectory& trajectory,
                                                 const Trajectory& truth,
                                                 bool aligned = false) {
  std::vector<Eigen::Vector3d> src, dst;
  for (size_t k = 0; k < truth.size(); ++k) {
    src.push_back(trajectory.knots()[k].world_from_cam.translation);
    dst.push_back(truth.knots()[k].world_from_cam.translation);
  }
  Sim3d truth_from_estimate;
  if (aligned) {
    EXPECT_TRUE(EstimateAlignment(AlignmentModel::kRigid3, src, dst, {},
                                  &truth_from_estimate));
  }
  double sum = 0, max = 0;
  int n = 0;
  for (size_t k = 0; k < src.size(); ++k) {
    const double d = (truth_from_estimate * src[k] - dst[k]).norm();
    sum += d * d;
    max = std::max(max, d);
    ++n;
  }
  return {std::sqrt(sum / n), max};
}

inline std::set<std::pair<image_t, point2D_t>> LinkedObservations(
    const Reconstruction& model) {
  std::set<std::pair<image_t, point2D_t>> linked;
  for (const auto& [id, image] : model.images) {
    for (point2D_t idx = 0; idx < image.points2D.size(); ++idx) {
      if (image.points2D[idx].HasPoint3D()) linked.insert({id, idx});
    }
  }
  return linked;
}

inline double OffsetError(const DualBundleResult& r, const SceneOptions& o) {
  return (r.time_offset_ns - kClockShiftNs) * 1e-9 - o.time_offset_s;
}

}  // namespace dual_test
}  // namespace dcslam
