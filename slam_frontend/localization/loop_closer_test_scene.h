// Synthetic stereo keyframe maps for the loop-closer tests (include only from
// *_test.cc). A camera drives around a circle looking along it, through a
// band of 3D points; its estimate drifts like a real odometry (a small yaw
// and scale error per keyframe step, so the map stays locally consistent
// while the error accumulates). Landmarks follow a tracker's rule: a point
// keeps its landmark while one of the last two keyframes of its segment saw
// it, and gets a new (duplicate) one when it comes back into view later.
//
// Descriptors come from a 3-level tree of centres (10 x 10 x 10 leaves), so a
// vocabulary trained in the test quantizes a point's observations to one
// word, and unrelated points share words as on real repetitive ground.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/bow/vocabulary.h"
#include "slam_frontend/features/keypoint_grid.h"
#include "slam_frontend/features/orb_extractor.h"
#include "slam_frontend/map/frame.h"
#include "slam_frontend/map/keyframe.h"
#include "slam_frontend/map/landmark.h"
#include "slam_frontend/map/map.h"
#include "slam_frontend/map/slam_camera.h"

namespace dcslam {
namespace loop_test {

constexpr double kFocal = 300.0;
constexpr double kBaseline = 0.063;
constexpr int kWidth = 640;
constexpr int kHeight = 360;
constexpr double kDegToRad = M_PI / 180.0;

inline std::shared_ptr<const SlamCamera> MakeCamera() {
  auto camera = std::make_shared<SlamCamera>();
  camera->camera =
      Camera::CreateFromModelName(1, "PINHOLE", kFocal, kWidth, kHeight);
  camera->camera.params = {kFocal, kFocal, 320.0, 180.0};
  camera->pinhole = StereoCamera{kFocal, kFocal, 320.0, 180.0, kBaseline};
  camera->width = kWidth;
  camera->height = kHeight;
  camera->max_x = static_cast<float>(kWidth);
  camera->max_y = static_cast<float>(kHeight);
  const OrbExtractorOptions orb_options;  // 8 levels, scale 1.2.
  const OrbExtractor orb(orb_options);
  camera->scale_factor = orb_options.scale_factor;
  camera->scales = orb.scales();
  camera->inv_sigma2 = orb.inv_sigma2();
  camera->close_depth_m = 35.0 * kBaseline;
  return camera;
}

inline Eigen::Quaterniond Yaw(double deg) {
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(deg * kDegToRad, Eigen::Vector3d::UnitY()));
}

// Flips `n` distinct random bits.
inline OrbDescriptor FlipBits(OrbDescriptor d, int n, std::mt19937_64* rng) {
  std::set<int> bits;
  while (static_cast<int>(bits.size()) < n) bits.insert((*rng)() % 256);
  for (const int b : bits) d[b >> 6] ^= uint64_t{1} << (b & 63);
  return d;
}

// Leaves ~24 bits from their siblings, ~70 from their cousins and ~128 from
// the rest; a point is a leaf plus 10 bits (so two points of one leaf are
// ~20 bits apart, within the matcher's th_low: repetitive texture).
class DescriptorTree {
 public:
  explicit DescriptorTree(std::mt19937_64* rng) {
    for (int a = 0; a < 10; ++a) {
      const OrbDescriptor top = {(*rng)(), (*rng)(), (*rng)(), (*rng)()};
      for (int b = 0; b < 10; ++b) {
        const OrbDescriptor mid = FlipBits(top, 24, rng);
        for (int c = 0; c < 10; ++c) leaves_.push_back(FlipBits(mid, 12, rng));
      }
    }
  }
  OrbDescriptor SamplePoint(std::mt19937_64* rng) const {
    return FlipBits(leaves_[(*rng)() % leaves_.size()], 10, rng);
  }

 private:
  std::vector<OrbDescriptor> leaves_;
};

struct ScenePoint {
  Eigen::Vector3d position;
  OrbDescriptor descriptor{};
  float angle_deg = 0.f;
  // Seen at level floor(log(detect_distance / d) / log(1.2)) from distance
  // d; not detected outside levels [0, 7].
  double detect_distance = 0.0;
  int tag = 0;  // Visibility class (KeyframeSpec::visible_tags).
};

struct KeyframeSpec {
  double phi_deg = 0.0;  // Position on the circle (the camera looks along).
  int segment = 0;       // Landmark tracks never cross segments.
  int submap = 0;
  uint32_t visible_tags = 1;  // Bit t: points of tag t are visible.
};

struct SceneOptions {
  double radius = 4.0;  // Of the path.
  int num_points = 2000;
  int num_tags = 1;
  double band = 3.0;      // Points within radius +- band ...
  double corridor = 0.5;  // ... but not within +- corridor of the path.
  double height = 1.5;    // |y| (y is down).
  int num_distractors = 30;
  double stereo_fraction = 0.8;
  double max_stereo_depth = 12.0;
  double pixel_noise = 0.3;  // Times the level's scale.
  int max_observation_flips = 3;
  double associated_fraction = 0.9;
  double landmark_noise_m = 0.005;
  // Odometry error per keyframe step: yaw about the camera, and the step's
  // length scaled by (1 + drift_scale).
  double drift_yaw_deg_per_step = 0.0;
  double drift_scale = 0.0;
  // Per segment: est_world_from_true_world where the segment starts (a jump,
  // or a private sub-map's arbitrary frame). Missing ones are identity.
  std::vector<Rigid3d> segment_frames;
  uint64_t seed = 1;
};

// The circle's pose at phi: center r (sin phi, 0, cos phi), looking along
// the tangent (yaw = phi + 90 deg about the downward y axis).
inline Rigid3d CirclePose(double radius, double phi_deg) {
  const double phi = phi_deg * kDegToRad;
  const Eigen::Vector3d center(radius * std::sin(phi), 0.0,
                               radius * std::cos(phi));
  return Rigid3d(Yaw(phi_deg + 90.0), center).Inverse();
}

class LoopScene {
 public:
  LoopScene(const SceneOptions& options, std::vector<KeyframeSpec> specs)
      : options_(options),
        specs_(std::move(specs)),
        camera_(MakeCamera()),
        rng_(options.seed),
        map_(std::make_unique<Map>()) {
    MakePoints();
    for (const KeyframeSpec& spec : specs_) {
      truth_.push_back(CirclePose(options_.radius, spec.phi_deg));
    }
    MakeEstimates();
    std::vector<std::vector<OrbDescriptor>> images;
    for (size_t k = 0; k < specs_.size(); ++k) {
      Render(k);
      images.push_back(features_[k]->descriptors);
    }
    VocabularyOptions vocabulary_options;
    vocabulary_options.branching_factor = 10;
    vocabulary_options.depth = 3;
    vocabulary_options.random_seed = options_.seed;
    vocabulary_ = Vocabulary::Train(images, vocabulary_options);
    for (auto& features : features_) {
      vocabulary_.Transform(features->descriptors, &features->bow,
                            &features->feature_vector, 2);
      features->has_bow = true;
    }
    BuildMap();
  }

  Map& map() { return *map_; }
  const Vocabulary& vocabulary() const { return vocabulary_; }
  const std::vector<std::shared_ptr<Keyframe>>& keyframes() const {
    return keyframes_;
  }
  // True cam_from_world per keyframe (id = index).
  const std::vector<Rigid3d>& truth() const { return truth_; }
  const std::vector<Rigid3d>& initial_estimates() const { return estimates_; }
  const std::vector<KeyframeSpec>& specs() const { return specs_; }
  // Every landmark the scene created (also those fused or erased since),
  // and the scene point of each.
  const std::vector<std::shared_ptr<Landmark>>& created_landmarks() const {
    return created_landmarks_;
  }
  int PointOf(size_t created_index) const {
    return landmark_points_[created_index];
  }

 private:
  void MakePoints() {
    const DescriptorTree tree(&rng_);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double r_min = options_.radius - options_.band;
    const double r_max = options_.radius + options_.band;
    while (static_cast<int>(points_.size()) <
           options_.num_points * options_.num_tags) {
      // Uniform over the annulus area.
      const double rho = std::sqrt(
          r_min * r_min + unit(rng_) * (r_max * r_max - r_min * r_min));
      const double phi = 2.0 * M_PI * unit(rng_);
      const double y = options_.height * (2.0 * unit(rng_) - 1.0);
      if (std::abs(rho - options_.radius) < options_.corridor) continue;
      ScenePoint point;
      point.position = {rho * std::sin(phi), y, rho * std::cos(phi)};
      point.descriptor = tree.SamplePoint(&rng_);
      point.angle_deg = static_cast<float>(360.0 * unit(rng_));
      point.detect_distance = 2.5 * std::pow(1.2, 8.0 * unit(rng_));
      point.tag = static_cast<int>(points_.size()) % options_.num_tags;
      points_.push_back(point);
    }
  }

  // Odometry: the true relative motion with a yaw error about the camera and
  // a scaled step, chained from the segment's start frame.
  void MakeEstimates() {
    for (size_t k = 0; k < specs_.size(); ++k) {
      const int segment = specs_[k].segment;
      if (k == 0 || specs_[k - 1].segment != segment) {
        const Rigid3d est_from_true =
            segment < static_cast<int>(options_.segment_frames.size())
                ? options_.segment_frames[segment]
                : Rigid3d();
        estimates_.push_back(truth_[k] * est_from_true.Inverse());
        continue;
      }
      const Rigid3d motion = truth_[k] * truth_[k - 1].Inverse();
      const Rigid3d noisy(motion.rotation,
                          (1.0 + options_.drift_scale) * motion.translation);
      const Rigid3d error(Yaw(options_.drift_yaw_deg_per_step),
                          Eigen::Vector3d::Zero());
      estimates_.push_back(error * noisy * estimates_.back());
    }
  }

  double Normal(double sigma) {
    return std::normal_distribution<double>(0.0, sigma)(rng_);
  }
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }

  void AddFeature(FrameFeatures* f, std::vector<int>* octaves,
                  const Eigen::Vector2f& pt, float u_right,
                  const OrbDescriptor& descriptor, float angle, int octave,
                  int truth) {
    OrbKeypoint kp;
    kp.pt = pt;
    kp.angle_deg = angle;
    kp.response = 1.f;
    kp.octave = octave;
    kp.size = static_cast<float>(31.0 * camera_->scales[octave]);
    f->keypoints.push_back(kp);
    f->points.push_back(pt);
    const float disparity = pt.x() - u_right;
    const bool stereo = u_right >= 0.f && disparity > 0.f;
    f->u_right.push_back(stereo ? u_right : -1.f);
    f->depth.push_back(
        stereo ? static_cast<float>(camera_->fx_baseline() / disparity) : -1.f);
    f->descriptors.push_back(descriptor);
    octaves->push_back(octave);
    feature_truth_.back().push_back(truth);
  }

  void Render(size_t k) {
    auto features = std::make_shared<FrameFeatures>();
    feature_truth_.emplace_back();
    std::vector<int> octaves;
    const Rigid3d& cam_from_world = truth_[k];
    const Eigen::Vector3d center = cam_from_world.Inverse().translation;
    for (int p = 0; p < static_cast<int>(points_.size()); ++p) {
      const ScenePoint& point = points_[p];
      if (((specs_[k].visible_tags >> point.tag) & 1u) == 0) continue;
      const Eigen::Vector3d point_cam = cam_from_world * point.position;
      if (point_cam.z() < 0.3) continue;
      const double distance = (point.position - center).norm();
      const int level = static_cast<int>(
          std::floor(std::log(point.detect_distance / distance) /
                     std::log(camera_->scale_factor)));
      if (level < 0 || level >= camera_->num_levels()) continue;
      const double sigma = options_.pixel_noise * camera_->scales[level];
      const Eigen::Vector2d uv = camera_->Project(point_cam);
      const Eigen::Vector2f pt(uv.x() + Normal(sigma), uv.y() + Normal(sigma));
      if (!camera_->IsInImage(pt.x(), pt.y())) continue;
      float u_right = -1.f;
      if (Uniform(0.0, 1.0) < options_.stereo_fraction &&
          point_cam.z() < options_.max_stereo_depth) {
        u_right = static_cast<float>(
            pt.x() - camera_->fx_baseline() / point_cam.z() + Normal(sigma));
      }
      const int flips = static_cast<int>(
          rng_() % static_cast<uint64_t>(options_.max_observation_flips + 1));
      const float angle = static_cast<float>(
          std::fmod(point.angle_deg + Normal(1.5) + 360.0, 360.0));
      AddFeature(features.get(), &octaves, pt, u_right,
                 FlipBits(point.descriptor, flips, &rng_), angle, level, p);
    }
    for (int i = 0; i < options_.num_distractors; ++i) {
      const Eigen::Vector2f pt(Uniform(0, kWidth), Uniform(0, kHeight));
      const int octave = static_cast<int>(rng_() % 8);
      const OrbDescriptor d = {rng_(), rng_(), rng_(), rng_()};
      AddFeature(features.get(), &octaves, pt, pt.x() - Uniform(1, 30), d,
                 Uniform(0, 360), octave, -1);
    }
    features->grid = std::make_unique<KeypointGrid>(
        features->points, octaves, camera_->width, camera_->height);
    features_.push_back(features);
  }

  struct Track {
    std::shared_ptr<Landmark> landmark;
    int point = 0;
    size_t first = 0, last = 0;
  };

  // Keyframes in order, each associated like a tracker would and connected
  // like local mapping would; landmark positions are set at the end in the
  // estimate's frame of the middle of their track.
  void BuildMap() {
    std::vector<Track> tracks;
    std::map<int, size_t> open;  // Point -> its current track.
    for (size_t k = 0; k < specs_.size(); ++k) {
      SlamFrame frame;
      frame.index = k;
      frame.timestamp_ns = static_cast<int64_t>(k) * 500000000;
      frame.camera = camera_;
      frame.features = features_[k];
      frame.has_pose = true;
      frame.cam_from_world = estimates_[k];
      frame.ResetMatches();
      if (specs_[k].submap != 0 &&
          map_->submaps().size() <= static_cast<size_t>(specs_[k].submap)) {
        map_->CreateSubMap(0, k, frame.timestamp_ns);
      }
      auto keyframe = map_->AddKeyframe(frame, specs_[k].submap);
      for (size_t j = 0; j < feature_truth_[k].size(); ++j) {
        const int p = feature_truth_[k][j];
        if (p < 0 || Uniform(0.0, 1.0) > options_.associated_fraction) continue;
        auto it = open.find(p);
        if (it == open.end() || tracks[it->second].last + 2 < k ||
            specs_[tracks[it->second].first].segment != specs_[k].segment) {
          Track track;
          track.landmark =
              map_->AddLandmark(points_[p].position, keyframe.get());
          track.point = p;
          track.first = k;
          tracks.push_back(track);
          it = open.insert_or_assign(p, tracks.size() - 1).first;
        }
        Track& track = tracks[it->second];
        track.last = k;
        Map::Associate(track.landmark, keyframe.get(),
                       static_cast<uint32_t>(j));
      }
      keyframe->UpdateConnections();
      keyframes_.push_back(keyframe);
    }
    for (const Track& track : tracks) {
      const size_t anchor = (track.first + track.last) / 2;
      const Rigid3d est_from_true =
          estimates_[anchor].Inverse() * truth_[anchor];
      const Eigen::Vector3d noise(Normal(options_.landmark_noise_m),
                                  Normal(options_.landmark_noise_m),
                                  Normal(options_.landmark_noise_m));
      track.landmark->position =
          est_from_true * points_[track.point].position + noise;
    }
    for (const Track& track : tracks) {
      track.landmark->UpdateDescriptor();
      track.landmark->UpdateNormalAndDepth();
      created_landmarks_.push_back(track.landmark);
      landmark_points_.push_back(track.point);
    }
  }

  SceneOptions options_;
  std::vector<KeyframeSpec> specs_;
  std::shared_ptr<const SlamCamera> camera_;
  std::mt19937_64 rng_;
  std::unique_ptr<Map> map_;
  Vocabulary vocabulary_;
  std::vector<ScenePoint> points_;
  std::vector<Rigid3d> truth_, estimates_;
  std::vector<std::shared_ptr<FrameFeatures>> features_;
  std::vector<std::vector<int>> feature_truth_;
  std::vector<std::shared_ptr<Keyframe>> keyframes_;
  std::vector<std::shared_ptr<Landmark>> created_landmarks_;
  std::vector<int> landmark_points_;
};

// Keyframes every `step_deg` from `from_deg` up to `to_deg` (inclusive).
inline std::vector<KeyframeSpec> Arc(double from_deg, double to_deg,
                                     double step_deg, int segment = 0,
                                     int submap = 0) {
  std::vector<KeyframeSpec> specs;
  for (double phi = from_deg; phi <= to_deg + 1e-9; phi += step_deg) {
    KeyframeSpec spec;
    spec.phi_deg = phi;
    spec.segment = segment;
    spec.submap = submap;
    specs.push_back(spec);
  }
  return specs;
}

struct PoseErrors {
  double rms_m = 0.0, max_m = 0.0, max_deg = 0.0;
};

// Of the given keyframes' current poses against the truth.
inline PoseErrors ComputeErrors(const std::vector<Rigid3d>& estimates,
                                const std::vector<Rigid3d>& truth) {
  PoseErrors e;
  for (size_t k = 0; k < estimates.size(); ++k) {
    const double d =
        (estimates[k].Inverse().translation - truth[k].Inverse().translation)
            .norm();
    const double deg =
        Eigen::AngleAxisd(estimates[k].rotation * truth[k].rotation.inverse())
            .angle() /
        kDegToRad;
    e.rms_m += d * d;
    e.max_m = std::max(e.max_m, d);
    e.max_deg = std::max(e.max_deg, deg);
  }
  if (!estimates.empty()) e.rms_m = std::sqrt(e.rms_m / estimates.size());
  return e;
}

}  // namespace loop_test
}  // namespace dcslam
