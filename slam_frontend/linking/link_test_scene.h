// A synthetic repetitive survey for the linker tests (include only from
// tests): bumpy ground with dense points whose ORB descriptors come from a
// few hundred shared bases, seen by a downward OPENCV camera (1280x720) on
// two overlapping passes. Pass 1 is split into groups 0 and 1, pass 2 is
// group 2; group 3 images ground 6 m away but its model was placed over
// the passes (a wrong alignment that descriptors alone would link); group
// 4 is one untracked image (no points) placed 5 cm off. Every group's model
// is offset by a few cm and tenths of a degree, as after alignment.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "colmap_ext/scene/reconstruction.h"
#include "slam_frontend/features/orb_descriptor.h"
#include "slam_frontend/linking/fragment_linker.h"

namespace dcslam {
namespace link_test {

inline constexpr int kWidth = 1280, kHeight = 720;
inline constexpr int64_t kImpostorGroup = 3;
inline constexpr int64_t kUntrackedGroup = 4;

struct SceneOptions {
  uint64_t seed = 7;
  int num_bases = 300;  // Distinct descriptors of the whole scene.
  // Flipped bits per point (over its base) and per observation: a true
  // match is ~20 bits away, a look-alike of the same base ~36.
  int point_noise_bits = 8;
  int obs_noise_bits = 10;
  double wrong_descriptor_fraction = 0.15;
  double keypoint_noise_px = 0.5;
  double points_per_m2 = 700;
  double detection_probability = 0.85;
  double tracked_probability = 0.8;  // Observation kept by the SLAM.
  int clutter_per_image = 150;       // Keypoints of no point.
  // Scales every group's offset (shift and angle) and the untracked
  // image's; 5 is a bad clock-offset prior (10-25 cm, 1-2.5 deg).
  double offset_scale = 1.0;
};

struct Scene {
  Camera camera;
  Reconstruction model;  // As after alignment.
  std::map<image_t, int64_t> group_of_image;
  std::map<image_t, LinkImageFeatures> features;
  std::map<image_t, Rigid3d> true_cam_from_world;
  // Per image and keypoint: the true point, -1 for clutter.
  std::map<image_t, std::vector<int64_t>> true_point;
  std::map<point3D_t, int64_t> true_point_of_landmark;
  std::vector<Eigen::Vector3d> true_xyz;  // Per true point.
  image_t untracked_image = kInvalidImageId;
};

inline std::string ImageName(image_t id) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "cam2/data/DOC_%05u.png", id);
  return buffer;
}

inline Camera LinkCamera() {
  Camera camera =
      Camera::CreateFromModelName(1, "OPENCV", 900, kWidth, kHeight);
  camera.params = {900, 905, 641.5, 358.5, -0.08, 0.02, 0.0005, -0.0003};
  return camera;
}

inline Eigen::Quaterniond SmallRotation(const Eigen::Vector3d& axis,
                                        double deg) {
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()));
}

// model_from_true: a rotation about `centre` and a translation.

class SceneBuilder {
 public:
  explicit SceneBuilder(const SceneOptions& options)
      : options_(options), rng_(options.seed) {}

  Scene Build() {
    scene_.camera = LinkCamera();
    scene_.model.cameras[1] = scene_.camera;
    MakeBases();
    AddPoints(-0.8, 3.8, -1.0, 2.0);
    AddPoints(-0.8, 2.3, 5.0, 7.0);
    const Rigid3d none;
    std::vector<Rigid3d> pass1, pass2, far;
    for (int i = 0; i <= 12; ++i) pass1.push_back(TruePose(0.25 * i, 0.0));
    for (int i = 0; i <= 12; ++i) pass2.push_back(TruePose(0.25 * i, 0.9));
    for (int i = 0; i <= 6; ++i) far.push_back(TruePose(0.25 * i, 6.0));
    AddGroup(0, {pass1.begin(), pass1.begin() + 7},
             GroupOffset({0.75, 0, 0}, {0.01, -0.02, 0.005}, {1, 2, 3}, 0.2));
    AddGroup(1, {pass1.begin() + 7, pass1.end()},
             GroupOffset({2.4, 0, 0}, {-0.03, 0.01, 0.01}, {-2, 1, 1}, 0.5));
    AddGroup(2, pass2,
             GroupOffset({1.5, 0.9, 0}, {0.02, 0.03, -0.01}, {1, -1, 2}, 0.4));
    // Shows ground 6 m away; placed over the passes.
    Rigid3d impostor = GroupOffset({0.75, 6.0, 0}, {0, 0, 0}, {0, 0, 1}, 0.5);
    impostor.translation.y() -= 5.3;
    AddGroup(kImpostorGroup, far, impostor);
    AddUntracked(TruePose(1.1, 0.45),
                 GroupOffset({1.1, 0.45, 0}, {0.03, -0.04, 0}, {1, 1, 0}, 0.3));
    for (const TruePoint& p : points_) scene_.true_xyz.push_back(p.xyz);
    return std::move(scene_);
  }

 private:
  struct TruePoint {
    Eigen::Vector3d xyz;
    OrbDescriptor descriptor;
  };

  // model_from_true: a rotation about `centre` and a shift, both scaled.
  Rigid3d GroupOffset(const Eigen::Vector3d& centre,
                      const Eigen::Vector3d& shift, const Eigen::Vector3d& axis,
                      double deg) const {
    const double s = options_.offset_scale;
    const Eigen::Quaterniond rotation = SmallRotation(axis, s * deg);
    return Rigid3d(rotation, centre + s * shift - rotation * centre);
  }

  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  double Gauss(double sigma) {
    return std::normal_distribution<double>(0.0, sigma)(rng_);
  }
  OrbDescriptor RandomDescriptor() {
    OrbDescriptor d;
    for (uint64_t& w : d) w = rng_();
    return d;
  }
  OrbDescriptor Flip(OrbDescriptor d, int bits) {
    for (int i = 0; i < bits; ++i) {
      const int b = static_cast<int>(rng_() % 256);
      d[b >> 6] ^= uint64_t{1} << (b & 63);
    }
    return d;
  }
  OrbDescriptor FromBase() {
    return Flip(bases_[rng_() % bases_.size()], options_.point_noise_bits);
  }

  void MakeBases() {
    for (int i = 0; i < options_.num_bases; ++i) {
      bases_.push_back(RandomDescriptor());
    }
  }

  void AddPoints(double x0, double x1, double y0, double y1) {
    const int n =
        static_cast<int>(options_.points_per_m2 * (x1 - x0) * (y1 - y0));
    for (int i = 0; i < n; ++i) {
      const double x = Uniform(x0, x1), y = Uniform(y0, y1);
      const double z = 0.02 * std::sin(3.1 * x) * std::cos(2.3 * y) +
                       0.01 * std::sin(11.0 * x + 7.0 * y);
      points_.push_back({Eigen::Vector3d(x, y, z), FromBase()});
    }
  }

  // Looking down, image x along world y, at ~1.2 m with a little sway.
  Rigid3d TruePose(double x, double y) {
    Eigen::Matrix3d world_from_cam;
    world_from_cam.col(0) = Eigen::Vector3d(0, 1, 0);
    world_from_cam.col(1) = Eigen::Vector3d(1, 0, 0);
    world_from_cam.col(2) = Eigen::Vector3d(0, 0, -1);
    const Eigen::Quaterniond sway =
        SmallRotation({Gauss(1), Gauss(1), Gauss(1)}, Uniform(0.5, 3.0));
    const Eigen::Quaterniond q = sway * Eigen::Quaterniond(world_from_cam);
    const Eigen::Vector3d centre(x + Gauss(0.01), y + Gauss(0.02),
                                 1.2 + Gauss(0.04));
    return Rigid3d(q.normalized(), centre).Inverse();
  }

  // Keypoints of an image: detected points (some with a wrong descriptor)
  // and clutter, shuffled; returns the true point per keypoint and, per
  // keypoint, whether its descriptor is right.
  image_t AddImage(const Rigid3d& cam_from_world, const Rigid3d& offset,
                   int64_t group, std::vector<char>* good) {
    const image_t id = next_id_++;
    struct Kp {
      Eigen::Vector2d xy;
      OrbDescriptor d;
      int64_t point;
      bool good;
    };
    std::vector<Kp> kps;
    for (size_t p = 0; p < points_.size(); ++p) {
      const Eigen::Vector3d in_cam = cam_from_world * points_[p].xyz;
      if (in_cam.z() < 0.1) continue;
      const Eigen::Vector2d n = in_cam.head<2>() / in_cam.z();
      if (std::abs(n.x()) > 0.9 || std::abs(n.y()) > 0.6) continue;
      Eigen::Vector2d xy = scene_.camera.ImgFromCam(in_cam);
      xy += Eigen::Vector2d(Gauss(options_.keypoint_noise_px),
                            Gauss(options_.keypoint_noise_px));
      if (xy.x() < 0 || xy.y() < 0 || xy.x() >= kWidth || xy.y() >= kHeight) {
        continue;
      }
      if (Uniform(0, 1) > options_.detection_probability) continue;
      const bool wrong = Uniform(0, 1) < options_.wrong_descriptor_fraction;
      OrbDescriptor d = Flip(points_[p].descriptor, options_.obs_noise_bits);
      if (wrong) d = (rng_() % 2) ? RandomDescriptor() : FromBase();
      kps.push_back({xy, d, static_cast<int64_t>(p), !wrong});
    }
    for (int i = 0; i < options_.clutter_per_image; ++i) {
      kps.push_back({Eigen::Vector2d(Uniform(0, kWidth), Uniform(0, kHeight)),
                     FromBase(), -1, false});
    }
    std::shuffle(kps.begin(), kps.end(), rng_);
    Image image;
    image.image_id = id;
    image.name = ImageName(id);
    image.camera_id = 1;
    image.cam_from_world = cam_from_world * offset.Inverse();
    LinkImageFeatures& features = scene_.features[id];
    features.keypoints.resize(kps.size(), 4);
    features.descriptors.resize(kps.size(), 32);
    std::vector<int64_t>& truth = scene_.true_point[id];
    good->clear();
    for (size_t k = 0; k < kps.size(); ++k) {
      Point2D point;
      point.xy = kps[k].xy.cast<float>().cast<double>();
      image.points2D.push_back(point);
      features.keypoints.row(k) << static_cast<float>(point.xy.x()),
          static_cast<float>(point.xy.y()), 1.f, 0.f;
      std::memcpy(features.descriptors.row(k).data(), kps[k].d.data(), 32);
      truth.push_back(kps[k].point);
      good->push_back(kps[k].good);
    }
    scene_.model.images[id] = std::move(image);
    scene_.group_of_image[id] = group;
    scene_.true_cam_from_world[id] = cam_from_world;
    return id;
  }

  // A fragment: the SLAM's landmarks are the points with >= 2 tracked
  // (right-descriptor) observations, at the offset truth plus 2 mm noise.
  void AddGroup(int64_t group, const std::vector<Rigid3d>& poses,
                const Rigid3d& offset) {
    std::map<int64_t, std::vector<TrackElement>> tracks;
    for (const Rigid3d& pose : poses) {
      std::vector<char> good;
      const image_t id = AddImage(pose, offset, group, &good);
      const std::vector<int64_t>& truth = scene_.true_point[id];
      for (size_t k = 0; k < truth.size(); ++k) {
        if (!good[k] || Uniform(0, 1) > options_.tracked_probability) continue;
        tracks[truth[k]].push_back({id, static_cast<point2D_t>(k)});
      }
    }
    for (const auto& [p, track] : tracks) {
      if (track.size() < 2) continue;
      const Eigen::Vector3d noisy =
          points_[p].xyz +
          Eigen::Vector3d(Gauss(0.002), Gauss(0.002), Gauss(0.002));
      const point3D_t id = scene_.model.AddPoint3D(offset * noisy, track);
      scene_.true_point_of_landmark[id] = p;
    }
  }

  void AddUntracked(const Rigid3d& pose, const Rigid3d& offset) {
    std::vector<char> good;
    scene_.untracked_image = AddImage(pose, offset, kUntrackedGroup, &good);
  }

  SceneOptions options_;
  std::mt19937_64 rng_;
  std::vector<OrbDescriptor> bases_;
  std::vector<TruePoint> points_;
  image_t next_id_ = 1;
  Scene scene_;
};

inline Scene MakeScene(const SceneOptions& options = SceneOptions()) {
  return SceneBuilder(options).Build();
}

// Linking quality against the truth. A merge (a landmark absorbed by
// another) is right when both are of the same true point; a true pair is
// two landmarks of different groups of one true point.
struct LinkQuality {
  int64_t merges = 0, correct_merges = 0;
  int64_t true_pairs = 0, merged_true_pairs = 0;
  int64_t added = 0, correct_added = 0;
  int64_t untracked_observations = 0, untracked_correct = 0;
  int64_t impostor_links = 0;  // Landmarks of the impostor and another group.
  double Precision() const {
    return merges == 0 ? 1.0 : static_cast<double>(correct_merges) / merges;
  }
  double Recall() const {
    return true_pairs == 0
               ? 1.0
               : static_cast<double>(merged_true_pairs) / true_pairs;
  }
  double AddedPrecision() const {
    return added == 0 ? 1.0 : static_cast<double>(correct_added) / added;
  }
};

inline LinkQuality Evaluate(const Scene& scene, const Reconstruction& before,
                            const Reconstruction& after) {
  LinkQuality q;
  // Where each original landmark ended: the point most of its old
  // keypoints observe now.
  std::map<point3D_t, point3D_t> final_of;
  for (const auto& [id, point] : before.points3D) {
    std::map<point3D_t, int> votes;
    for (const TrackElement& el : point.track) {
      const point3D_t now =
          after.images.at(el.image_id).points2D[el.point2D_idx].point3D_id;
      if (now != kInvalidPoint3DId) ++votes[now];
    }
    point3D_t best = kInvalidPoint3DId;
    int most = 0;
    for (const auto& [now, n] : votes) {
      if (n > most) best = now, most = n;
    }
    final_of[id] = best;
  }
  std::map<point3D_t, std::vector<point3D_t>> members;
  for (const auto& [id, f] : final_of) {
    if (f != kInvalidPoint3DId) members[f].push_back(id);
  }
  const auto truth = [&](point3D_t id) {
    return scene.true_point_of_landmark.at(id);
  };
  for (const auto& [f, list] : members) {
    for (point3D_t m : list) {
      if (m == f) continue;
      ++q.merges;
      q.correct_merges += truth(m) == truth(f) ? 1 : 0;
    }
  }
  const auto group_of = [&](point3D_t id) {
    return scene.group_of_image.at(before.points3D.at(id).track[0].image_id);
  };
  std::map<int64_t, std::vector<point3D_t>> by_truth;
  for (const auto& [id, point] : before.points3D) {
    by_truth[truth(id)].push_back(id);
  }
  for (const auto& [t, list] : by_truth) {
    for (size_t a = 0; a < list.size(); ++a) {
      for (size_t b = a + 1; b < list.size(); ++b) {
        if (group_of(list[a]) == group_of(list[b])) continue;
        ++q.true_pairs;
        q.merged_true_pairs +=
            final_of.at(list[a]) != kInvalidPoint3DId &&
                    final_of.at(list[a]) == final_of.at(list[b])
                ? 1
                : 0;
      }
    }
  }
  for (const auto& [f, point] : after.points3D) {
    bool impostor = false, other = false;
    for (const TrackElement& el : point.track) {
      const int64_t g = scene.group_of_image.at(el.image_id);
      (g == kImpostorGroup ? impostor : other) = true;
      if (before.images.at(el.image_id).points2D[el.point2D_idx].HasPoint3D())
        continue;
      const bool right =
          scene.true_point.at(el.image_id)[el.point2D_idx] == truth(f);
      ++q.added;
      q.correct_added += right ? 1 : 0;
      if (el.image_id == scene.untracked_image) {
        ++q.untracked_observations;
        q.untracked_correct += right ? 1 : 0;
      }
    }
    q.impostor_links += impostor && other ? 1 : 0;
  }
  return q;
}

}  // namespace link_test
}  // namespace dcslam
