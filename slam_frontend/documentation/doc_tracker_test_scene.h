// A synthetic documentation sequence for the tracker tests (include only
// from tests): a downward camera ~1 m above bumpy textured ground (unique
// random descriptors) moving ~0.12 m per frame at 4 Hz, with sway, turns
// and speed changes; the localization trajectory of a forward camera
// (world_from_cam0 = world_from_cam2 * cam2_from_cam0, 20 Hz) and a
// documentation clock offset prior that is 20 ms off.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include "colmap_ext/geometry/trajectory.h"
#include "slam_frontend/bow/vocabulary.h"
#include "slam_frontend/documentation/doc_frame_builder.h"
#include "slam_frontend/map/frame.h"

namespace dcslam {
namespace doc_tracker_test {

constexpr int kWidth = 640, kHeight = 480;
constexpr double kFocal = 500.0;
constexpr double kDegToRad = M_PI / 180.0;
constexpr int64_t kFramePeriodNs = 250000000;  // 4 Hz.
constexpr int64_t kFirstFrameNs = 1000000000;
// Localization time = documentation time + kTrueOffsetNs; the prior given
// to the tracker is kOffsetErrorNs off.
constexpr int64_t kTrueOffsetNs = 100000000;
constexpr int64_t kOffsetErrorNs = 20000000;
constexpr double kSpeed = 0.48;  // m/s: 0.12 m per frame.

struct SequenceOptions {
  int num_frames = 40;
  // The camera rests for the first frames (until 0.6 s), then accelerates.
  bool standing_start = false;
  // Dropouts: frames without features, or with features of another place.
  std::set<int> empty_frames;
  std::set<int> foreign_frames;
  double points_per_m2 = 420;
  int num_distractors = 30;  // Per frame.
  double pixel_noise = 0.4;  // Times the level's scale.
  int max_flipped_bits = 6;
  uint64_t seed = 1;
};

struct GroundPoint {
  Eigen::Vector3d position;
  OrbDescriptor descriptor{};
  double angle_rad = 0;  // Of the texture, on the ground.
  int octave = 0;
};

inline OrbDescriptor RandomDescriptor(std::mt19937_64* rng) {
  return {(*rng)(), (*rng)(), (*rng)(), (*rng)()};
}

inline OrbDescriptor FlipUpTo(OrbDescriptor d, int max_bits,
                              std::mt19937_64* rng) {
  const int n = static_cast<int>((*rng)() % (max_bits + 1));
  std::set<int> bits;
  while (static_cast<int>(bits.size()) < n) bits.insert((*rng)() % 256);
  for (const int b : bits) d[b >> 6] ^= uint64_t{1} << (b & 63);
  return d;
}

// Distance travelled along the path at documentation time t (s from the
// first frame): constant speed with a +-8% oscillation, or resting until
// 0.6 s and then accelerating with a 0.1 s time constant.
inline double PathPosition(double t, bool standing_start) {
  if (!standing_start) return kSpeed * t + 0.03 * std::sin(1.3 * t);
  if (t <= 0.6) return 0;
  const double s = t - 0.6;
  return kSpeed * (s - 0.1 * (1 - std::exp(-s / 0.1)));
}

// True world_from_cam2 (z up, ground near z = 0; the camera looks down
// with image x along +x of the world).
inline Rigid3d TrueWorldFromCam(double t, bool standing_start) {
  const double x = PathPosition(t, standing_start);
  const Eigen::Vector3d center(x, 0.05 * std::sin(0.7 * x / kSpeed),
                               1.0 + 0.03 * std::sin(0.9 * x / kSpeed));
  const double yaw = 4 * kDegToRad * std::sin(0.5 * x / kSpeed);
  const double tilt = 1.5 * kDegToRad * std::sin(1.1 * x / kSpeed);
  const Eigen::Quaterniond rotation =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());  // Looking down.
  return Rigid3d(rotation, center);
}

inline double GroundHeight(double x, double y) {
  return 0.04 * std::sin(2.1 * x) * std::cos(1.7 * y);
}

class Sequence {
 public:
  explicit Sequence(const SequenceOptions& options)
      : options_(options), rng_(options.seed) {
    camera_ = MakeDocumentationCamera(
        Camera::CreateFromModelName(1, "PINHOLE", kFocal, kWidth, kHeight),
        DocFeatureOptions());
    // The forward localization camera, 30 cm ahead of and above cam2.
    cam0_from_cam2_ = Rigid3d(
        Eigen::Quaterniond(Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitX())),
        Eigen::Vector3d(0.05, -0.1, 0.3));
    MakeGround();
    MakeTrajectory();
    for (int k = 0; k < options_.num_frames; ++k) {
      truth_.push_back(TrueWorldFromCam(Seconds(k), options_.standing_start));
      frames_.push_back(Render(k));
    }
    TrainVocabulary();
  }

  std::shared_ptr<const SlamCamera> camera() const { return camera_; }
  const Trajectory& trajectory() const { return trajectory_; }
  const Rigid3d& cam0_from_cam2() const { return cam0_from_cam2_; }
  int64_t prior_offset_ns() const { return kTrueOffsetNs + kOffsetErrorNs; }
  const Vocabulary& vocabulary() const { return vocabulary_; }
  int num_frames() const { return options_.num_frames; }
  const SlamFrame& frame(int k) const { return frames_[k]; }
  // True world_from_cam2 of frame k.
  const Rigid3d& truth(int k) const { return truth_[k]; }

 private:
  static double Seconds(int k) { return k * kFramePeriodNs * 1e-9; }

  void MakeGround() {
    const double x0 = -1.0, x1 = kSpeed * Seconds(options_.num_frames) + 1.2;
    const double y0 = -0.9, y1 = 0.9;
    const int n =
        static_cast<int>(options_.points_per_m2 * (x1 - x0) * (y1 - y0));
    std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1),
        relief(-0.01, 0.01), unit(0, 1);
    for (int i = 0; i < n; ++i) {
      GroundPoint point;
      const double x = ux(rng_), y = uy(rng_);
      point.position = {x, y, GroundHeight(x, y) + relief(rng_)};
      point.descriptor = RandomDescriptor(&rng_);
      point.angle_rad = 2 * M_PI * unit(rng_);
      const double level = unit(rng_);
      point.octave = level < 0.5 ? 0 : level < 0.8 ? 1 : 2;
      ground_.push_back(point);
    }
  }

  // 20 Hz in localization time, from before the first image to after the
  // last (so every prediction, also with the offset error, is covered).
  void MakeTrajectory() {
    const Rigid3d cam2_from_cam0 = cam0_from_cam2_.Inverse();
    const int64_t start = kFirstFrameNs + kTrueOffsetNs - 500000000;
    const int64_t end = kFirstFrameNs + kTrueOffsetNs +
                        options_.num_frames * kFramePeriodNs + 500000000;
    for (int64_t t = start; t <= end; t += 50000000) {
      const double doc_s = (t - kTrueOffsetNs - kFirstFrameNs) * 1e-9;
      trajectory_.Add(
          t, TrueWorldFromCam(doc_s, options_.standing_start) * cam2_from_cam0);
    }
  }

  OrbKeypoint Keypoint(const Eigen::Vector2d& uv, int octave,
                       double angle_deg) const {
    OrbKeypoint kp;
    kp.pt = uv.cast<float>();
    kp.octave = octave;
    kp.size = static_cast<float>(31 * camera_->scales[octave]);
    kp.angle_deg = static_cast<float>(std::fmod(angle_deg + 720.0, 360.0));
    kp.response = 1.f;
    return kp;
  }

  SlamFrame Render(int k) {
    const Rigid3d cam_from_world = truth_[k].Inverse();
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    OrbFeatures orb;
    const bool foreign = options_.foreign_frames.count(k) > 0;
    if (options_.empty_frames.count(k) == 0 && !foreign) {
      for (const GroundPoint& point : ground_) {
        const Eigen::Vector3d p = cam_from_world * point.position;
        if (p.z() < 0.1) continue;
        const double scale = camera_->scales[point.octave];
        const Eigen::Vector2d uv =
            camera_->Project(p) + options_.pixel_noise * scale *
                                      Eigen::Vector2d(noise(rng_), noise(rng_));
        if (uv.x() < 10 || uv.x() > kWidth - 10 || uv.y() < 10 ||
            uv.y() > kHeight - 10) {
          continue;
        }
        // The texture's direction as the image shows it.
        const Eigen::Vector3d along =
            point.position + 0.01 * Eigen::Vector3d(std::cos(point.angle_rad),
                                                    std::sin(point.angle_rad),
                                                    0);
        const Eigen::Vector2d d =
            camera_->Project(cam_from_world * along) - camera_->Project(p);
        orb.keypoints.push_back(
            Keypoint(uv, point.octave,
                     std::atan2(d.y(), d.x()) / kDegToRad + 1.5 * noise(rng_)));
        orb.descriptors.push_back(
            FlipUpTo(point.descriptor, options_.max_flipped_bits, &rng_));
      }
    }
    const int num_random = foreign                 ? 500
                           : orb.keypoints.empty() ? 0
                                                   : options_.num_distractors;
    for (int i = 0; i < num_random; ++i) {
      const Eigen::Vector2d uv(10 + unit(rng_) * (kWidth - 20),
                               10 + unit(rng_) * (kHeight - 20));
      orb.keypoints.push_back(
          Keypoint(uv, static_cast<int>(rng_() % 3), 360 * unit(rng_)));
      orb.descriptors.push_back(RandomDescriptor(&rng_));
    }
    // Random order, as an extractor's is unrelated to the scene's.
    std::vector<size_t> order(orb.keypoints.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng_);
    OrbFeatures shuffled;
    for (const size_t i : order) {
      shuffled.keypoints.push_back(orb.keypoints[i]);
      shuffled.descriptors.push_back(orb.descriptors[i]);
    }
    SlamFrame frame;
    frame.index = static_cast<uint64_t>(k);
    frame.timestamp_ns = kFirstFrameNs + k * kFramePeriodNs;
    frame.camera = camera_;
    frame.features = MakeFrameFeatures(*camera_, shuffled, {}, {});
    frame.ResetMatches();
    return frame;
  }

  // A small vocabulary (k = 10, 3 levels) of the ground's descriptors.
  void TrainVocabulary() {
    std::vector<std::vector<OrbDescriptor>> images(1);
    for (const GroundPoint& point : ground_) {
      if (images.back().size() == 400) images.emplace_back();
      images.back().push_back(point.descriptor);
    }
    VocabularyOptions options;
    options.branching_factor = 10;
    options.depth = 3;
    options.random_seed = options_.seed;
    vocabulary_ = Vocabulary::Train(images, options);
  }

  SequenceOptions options_;
  std::mt19937_64 rng_;
  std::shared_ptr<const SlamCamera> camera_;
  Rigid3d cam0_from_cam2_;
  std::vector<GroundPoint> ground_;
  Trajectory trajectory_;
  std::vector<Rigid3d> truth_;
  std::vector<SlamFrame> frames_;
  Vocabulary vocabulary_;
};

}  // namespace doc_tracker_test
}  // namespace dcslam
