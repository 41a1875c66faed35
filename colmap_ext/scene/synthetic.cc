#include "colmap_ext/scene/synthetic.h"

#include <algorithm>
#include <map>
#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {

void SyntheticSceneOptions::Check() const {
  DCSLAM_CHECK(num_images >= 2, "Synthetic.num_images must be >= 2");
  DCSLAM_CHECK(num_points >= 10, "Synthetic.num_points must be >= 10");
  DCSLAM_CHECK(num_passes >= 1 && num_passes <= num_images,
               "Synthetic.num_passes must be in [1, num_images]");
  DCSLAM_CHECK(patch_size_m > 0 && height_m > 0, "Synthetic sizes must be > 0");
  DCSLAM_CHECK(width > 0 && height > 0 && focal_length_px > 0,
               "Synthetic camera must have positive size and focal length");
  DCSLAM_CHECK(keypoint_noise_px >= 0 && num_distractor_keypoints >= 0 &&
                   min_shared_points >= 5,
               "Synthetic noise/distractors >= 0 and min_shared_points >= 5");
}

namespace {

double GroundHeight(double x, double y, double relief) {
  return relief * (std::sin(1.7 * x) * std::cos(1.3 * y) +
                   0.5 * std::sin(3.1 * x + 0.7 * y));
}

// Camera looking straight down (z into the ground), x along the pass.
Rigid3d DownwardCamFromWorld(const Eigen::Vector3d& center, double yaw) {
  const Eigen::Matrix3d world_from_cam =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return Rigid3d(Eigen::Quaterniond(world_from_cam), center).Inverse();
}

Camera MakeCamera(const SyntheticSceneOptions& o) {
  Camera camera = Camera::CreateFromModelId(
      1, o.camera_model, o.focal_length_px, o.width, o.height);
  // Mild distortion so undistortion paths are exercised.
  const std::vector<size_t> extra = CameraModelExtraParamsIdxs(o.camera_model);
  if (!extra.empty()) camera.params[extra[0]] = 0.01;
  camera.has_prior_focal_length = true;
  return camera;
}

}  // namespace

Reconstruction SynthesizeScene(const SyntheticSceneOptions& o) {
  o.Check();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, o.keypoint_noise_px);
  Reconstruction rec;
  const Camera camera = MakeCamera(o);
  rec.cameras[camera.camera_id] = camera;

  // Lawn-mower passes: images split evenly, alternate direction.
  const int per_pass = (o.num_images + o.num_passes - 1) / o.num_passes;
  const double spacing =
      o.num_passes > 1 ? o.patch_size_m / (o.num_passes - 1) : 0.0;
  for (int i = 0; i < o.num_images; ++i) {
    const int pass = i / per_pass;
    const int k = i % per_pass;
    const double along =
        per_pass > 1 ? o.patch_size_m * k / (per_pass - 1) : 0.0;
    const bool forward = pass % 2 == 0;
    const double x = forward ? along : o.patch_size_m - along;
    const double y = pass * spacing;
    Image image;
    image.image_id = static_cast<image_t>(i + 1);
    char name[32];
    std::snprintf(name, sizeof(name), "images/img_%05d.png", i);
    image.name = name;
    image.camera_id = camera.camera_id;
    image.cam_from_world = DownwardCamFromWorld(
        Eigen::Vector3d(x, y, o.height_m), forward ? 0.0 : M_PI);
    rec.images[image.image_id] = image;
  }

  const double margin = 0.5 * o.height_m;
  for (int p = 0; p < o.num_points; ++p) {
    const double x = -margin + (o.patch_size_m + 2 * margin) * uniform(rng);
    const double y = -margin + (o.patch_size_m + 2 * margin) * uniform(rng);
    const Eigen::Vector3d xyz(x, y, GroundHeight(x, y, o.relief_m));
    std::vector<std::pair<image_t, Eigen::Vector2d>> views;
    for (const auto& [id, image] : rec.images) {
      const Eigen::Vector3d in_cam = image.cam_from_world * xyz;
      if (in_cam.z() < 0.1) continue;
      const Eigen::Vector2d xy = camera.ImgFromCam(in_cam);
      if (xy.x() < 1 || xy.y() < 1 || xy.x() > o.width - 1 ||
          xy.y() > o.height - 1) {
        continue;
      }
      views.emplace_back(id, xy);
    }
    if (views.size() < 2) continue;
    std::vector<TrackElement> track;
    for (auto& [id, xy] : views) {
      Image& image = rec.images[id];
      Point2D point;
      point.xy = xy + Eigen::Vector2d(noise(rng), noise(rng));
      image.points2D.push_back(point);
      track.push_back({id, static_cast<point2D_t>(image.points2D.size() - 1)});
    }
    const uint8_t shade = static_cast<uint8_t>(64 + 128 * uniform(rng));
    rec.AddPoint3D(xyz, track,
                   Eigen::Matrix<uint8_t, 3, 1>(shade, shade, shade));
  }

  // Distractors, then shuffle each image's points2D and remap tracks.
  for (auto& [id, image] : rec.images) {
    for (int d = 0; d < o.num_distractor_keypoints; ++d) {
      Point2D point;
      point.xy =
          Eigen::Vector2d(o.width * uniform(rng), o.height * uniform(rng));
      image.points2D.push_back(point);
    }
    std::vector<point2D_t> order(image.points2D.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<Point2D> shuffled(order.size());
    for (size_t k = 0; k < order.size(); ++k) {
      shuffled[k] = image.points2D[order[k]];
      if (shuffled[k].HasPoint3D()) {
        for (TrackElement& el : rec.points3D[shuffled[k].point3D_id].track) {
          if (el.image_id == id && el.point2D_idx == order[k]) {
            el.point2D_idx = static_cast<point2D_t>(k);
            break;
          }
        }
      }
    }
    image.points2D = std::move(shuffled);
  }
  rec.UpdateReprojectionErrors();
  rec.Validate();
  return rec;
}

namespace {

Eigen::Matrix3d CalibrationMatrix(const Camera& camera) {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = camera.FocalLengthX();
  k(1, 1) = camera.FocalLengthY();
  k(0, 2) = camera.PrincipalPointX();
  k(1, 2) = camera.PrincipalPointY();
  return k;
}

TwoViewGeometry TrueGeometry(const Reconstruction& scene, const Image& a,
                             const Image& b) {
  TwoViewGeometry g;
  g.config = TwoViewGeometry::kCalibrated;
  const Rigid3d b_from_a = b.cam_from_world * a.cam_from_world.Inverse();
  const Eigen::Vector3d t = b_from_a.translation.normalized();
  g.E = Hat<double>(t) * b_from_a.rotation.toRotationMatrix();
  const Eigen::Matrix3d ka = CalibrationMatrix(scene.cameras.at(a.camera_id));
  const Eigen::Matrix3d kb = CalibrationMatrix(scene.cameras.at(b.camera_id));
  g.F = kb.inverse().transpose() * g.E * ka.inverse();
  g.F /= g.F.norm();
  const Eigen::Quaterniond& q = b_from_a.rotation;
  g.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  g.tvec = t;
  return g;
}

}  // namespace

SyntheticDatabaseStats WriteSyntheticDatabase(
    const Reconstruction& scene, const SyntheticSceneOptions& options,
    Database* db) {
  std::mt19937_64 rng(options.seed + 1);
  std::uniform_int_distribution<int> byte(0, 255);
  SyntheticDatabaseStats stats;
  DatabaseTransaction transaction(db);
  for (const auto& [id, camera] : scene.cameras) db->WriteCamera(camera, true);
  // One descriptor per 3D point so every view of it matches the others.
  std::map<point3D_t, std::vector<uint8_t>> point_descriptors;
  for (const auto& [pid, point] : scene.points3D) {
    std::vector<uint8_t>& d = point_descriptors[pid];
    d.resize(128);
    for (uint8_t& v : d) v = static_cast<uint8_t>(byte(rng));
  }
  for (const auto& [id, image] : scene.images) {
    DatabaseImage row;
    row.image_id = id;
    row.name = image.name;
    row.camera_id = image.camera_id;
    db->WriteImage(row, true);
    FeatureKeypointsBlob keypoints(image.points2D.size(), 6);
    FeatureDescriptorsBlob descriptors(image.points2D.size(), 128);
    for (size_t k = 0; k < image.points2D.size(); ++k) {
      const Point2D& p = image.points2D[k];
      keypoints.row(k) << p.xy.x(), p.xy.y(), 1, 0, 0, 1;
      for (int c = 0; c < 128; ++c) {
        descriptors(k, c) = p.HasPoint3D() ? point_descriptors[p.point3D_id][c]
                                           : static_cast<uint8_t>(byte(rng));
      }
    }
    db->WriteKeypoints(id, keypoints);
    db->WriteDescriptors(id, descriptors);
    stats.num_keypoints += image.points2D.size();
  }
  stats.num_images = scene.images.size();
  for (auto a = scene.images.begin(); a != scene.images.end(); ++a) {
    std::map<point3D_t, point2D_t> in_a;
    for (size_t k = 0; k < a->second.points2D.size(); ++k) {
      if (a->second.points2D[k].HasPoint3D()) {
        in_a[a->second.points2D[k].point3D_id] = k;
      }
    }
    for (auto b = std::next(a); b != scene.images.end(); ++b) {
      std::vector<std::pair<point2D_t, point2D_t>> pairs;
      for (size_t k = 0; k < b->second.points2D.size(); ++k) {
        const Point2D& p = b->second.points2D[k];
        const auto it = p.HasPoint3D() ? in_a.find(p.point3D_id) : in_a.end();
        if (it != in_a.end()) pairs.emplace_back(it->second, k);
      }
      if (static_cast<int>(pairs.size()) < options.min_shared_points) continue;
      FeatureMatchesBlob matches(pairs.size(), 2);
      for (size_t m = 0; m < pairs.size(); ++m) {
        matches(m, 0) = pairs[m].first;
        matches(m, 1) = pairs[m].second;
      }
      db->WriteMatches(a->first, b->first, matches);
      TwoViewGeometry geometry = TrueGeometry(scene, a->second, b->second);
      geometry.matches = matches;
      db->WriteTwoViewGeometry(a->first, b->first, geometry);
      ++stats.num_matched_pairs;
    }
  }
  transaction.Commit();
  return stats;
}

}  // namespace dcslam
