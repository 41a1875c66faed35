#include "slam_frontend/documentation/doc_init_matching.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "colmap_ext/util/check.h"
#include "slam_frontend/documentation/doc_frame_builder.h"

namespace dcslam {
namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr double kFocal = 500.0;
constexpr double kDegToRad = M_PI / 180.0;

// A downward view of repetitive ground (a lawn): the same few motifs tile
// the ground every kTileM (48 px in the image at 1 m), the tiling turned
// against the motion so look-alikes are not all on one epipolar line.
constexpr double kTileM = 0.096;
constexpr double kTileAngleDeg = 17.0;
// Tiles are placed irregularly, by up to this much (6 px) each way.
constexpr double kTileJitterM = 0.012;
constexpr int kNumMotifs = 8;
// A point of a tile differs from its motif in up to kInstanceBits bits and
// each observation from its point in up to kObservationBits: copies are
// nearly as close as the true match.
constexpr int kInstanceBits = 2;
constexpr int kObservationBits = 5;
constexpr int kNumDistractors = 50;  // Per view, unique descriptors.
constexpr double kPixelNoise = 0.3;

struct GroundPoint {
  Eigen::Vector3d position;  // In view 1's camera frame.
  OrbDescriptor descriptor{};
  float angle_deg = 0.f;
  int octave = 0;
};

struct View {
  std::shared_ptr<FrameFeatures> features;
  std::vector<int> truth;  // Per feature: ground point or -1.
};

OrbDescriptor RandomDescriptor(std::mt19937_64* rng) {
  return {(*rng)(), (*rng)(), (*rng)(), (*rng)()};
}

// Flips up to `max_bits` distinct random bits.
OrbDescriptor FlipUpTo(OrbDescriptor d, int max_bits, std::mt19937_64* rng) {
  const int n = static_cast<int>((*rng)() % (max_bits + 1));
  std::set<int> bits;
  while (static_cast<int>(bits.size()) < n) bits.insert((*rng)() % 256);
  for (const int b : bits) d[b >> 6] ^= uint64_t{1} << (b & 63);
  return d;
}

std::shared_ptr<const SlamCamera> TestCamera() {
  return MakeDocumentationCamera(
      Camera::CreateFromModelName(1, "PINHOLE", kFocal, kWidth, kHeight),
      DocFeatureOptions());
}

// Tiles over the footprint of both views at ~1 m (bumpy by +-2 cm).
std::vector<GroundPoint> TiledGround(std::mt19937_64* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<OrbDescriptor> motifs;
  std::vector<Eigen::Vector2d> offsets;
  std::vector<float> angles;
  for (int m = 0; m < kNumMotifs; ++m) {
    motifs.push_back(RandomDescriptor(rng));
    offsets.emplace_back(unit(*rng) * kTileM, unit(*rng) * kTileM);
    angles.push_back(static_cast<float>(360.0 * unit(*rng)));
  }
  const Eigen::Rotation2Dd turn(kTileAngleDeg * kDegToRad);
  std::vector<GroundPoint> ground;
  for (int i = -16; i <= 16; ++i) {
    for (int j = -16; j <= 16; ++j) {
      const Eigen::Vector2d jitter(kTileJitterM * (2 * unit(*rng) - 1),
                                   kTileJitterM * (2 * unit(*rng) - 1));
      for (int m = 0; m < kNumMotifs; ++m) {
        const Eigen::Vector2d xy =
            turn * (Eigen::Vector2d(i, j) * kTileM + offsets[m] + jitter);
        if (std::abs(xy.x()) > 0.85 || std::abs(xy.y()) > 0.6) continue;
        GroundPoint point;
        const double z =
            1.0 + 0.02 * std::sin(7 * xy.x()) * std::cos(5 * xy.y());
        point.position = Eigen::Vector3d(xy.x(), xy.y(), z);
        point.descriptor = FlipUpTo(motifs[m], kInstanceBits, rng);
        point.angle_deg = angles[m];
        point.octave = m % 3;
        ground.push_back(point);
      }
    }
  }
  return ground;
}

// The features of the ground seen with cam_from_ground (its image rotation
// turns the keypoint angles), plus distractors, in random order.
View Render(const SlamCamera& camera, const std::vector<GroundPoint>& ground,
            const Rigid3d& cam_from_ground, std::mt19937_64* rng) {
  std::normal_distribution<double> noise(0.0, kPixelNoise);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d x_axis =
      cam_from_ground.rotation * Eigen::Vector3d::UnitX();
  const double turn_deg = std::atan2(x_axis.y(), x_axis.x()) / kDegToRad;
  std::vector<std::pair<OrbKeypoint, int>> raws;
  for (size_t p = 0; p < ground.size(); ++p) {
    const Eigen::Vector3d point = cam_from_ground * ground[p].position;
    const double scale = camera.scales[ground[p].octave];
    const Eigen::Vector2d uv =
        camera.Project(point) +
        scale * Eigen::Vector2d(noise(*rng), noise(*rng));
    if (uv.x() < 10 || uv.x() > kWidth - 10 || uv.y() < 10 ||
        uv.y() > kHeight - 10) {
      continue;
    }
    OrbKeypoint kp;
    kp.pt = uv.cast<float>();
    kp.octave = ground[p].octave;
    kp.size = static_cast<float>(31 * scale);
    kp.angle_deg = static_cast<float>(
        std::fmod(ground[p].angle_deg + turn_deg + 2 * noise(*rng) + 720, 360));
    raws.emplace_back(kp, static_cast<int>(p));
  }
  for (int k = 0; k < kNumDistractors; ++k) {
    OrbKeypoint kp;
    kp.pt = Eigen::Vector2f(10 + unit(*rng) * (kWidth - 20),
                            10 + unit(*rng) * (kHeight - 20));
    kp.octave = static_cast<int>((*rng)() % 3);
    kp.angle_deg = static_cast<float>(360 * unit(*rng));
    raws.emplace_back(kp, -1);
  }
  std::shuffle(raws.begin(), raws.end(), *rng);
  OrbFeatures orb;
  View view;
  for (const auto& [kp, p] : raws) {
    orb.keypoints.push_back(kp);
    orb.descriptors.push_back(
        p >= 0 ? FlipUpTo(ground[p].descriptor, kObservationBits, rng)
               : RandomDescriptor(rng));
    view.truth.push_back(p);
  }
  view.features = MakeFrameFeatures(camera, orb, {}, {});
  return view;
}

struct Scene {
  std::shared_ptr<const SlamCamera> camera;
  Rigid3d cam2_from_cam1;
  View view1, view2;
};

// View 2: the camera moved 0.12 m along the image x axis (60 px of the
// ground at 1 m) and a little sideways, turning 2 deg about its axis.
Scene MakeScene(uint64_t seed) {
  std::mt19937_64 rng(seed);
  Scene scene;
  scene.camera = TestCamera();
  const std::vector<GroundPoint> ground = TiledGround(&rng);
  const Rigid3d cam1_from_cam2(Eigen::Quaterniond(Eigen::AngleAxisd(
                                   2 * kDegToRad, Eigen::Vector3d::UnitZ())),
                               Eigen::Vector3d(0.12, 0.01, 0.005));
  scene.cam2_from_cam1 = cam1_from_cam2.Inverse();
  scene.view1 = Render(*scene.camera, ground, Rigid3d(), &rng);
  scene.view2 = Render(*scene.camera, ground, scene.cam2_from_cam1, &rng);
  return scene;
}

struct Quality {
  int expected = 0;  // Ground points seen in both views.
  int correct = 0;
  int total = 0;
  double Precision() const {
    return total == 0 ? 0.0 : static_cast<double>(correct) / total;
  }
  double Recall() const {
    return expected == 0 ? 0.0 : static_cast<double>(correct) / expected;
  }
};

Quality Evaluate(const Scene& scene, const FeatureMatches& matches) {
  Quality quality;
  std::set<int> in_view1(scene.view1.truth.begin(), scene.view1.truth.end());
  for (const int p : scene.view2.truth) {
    if (p >= 0 && in_view1.count(p)) ++quality.expected;
  }
  std::set<uint32_t> used1, used2;
  for (const auto& [i1, i2] : matches) {
    EXPECT_TRUE(used1.insert(i1).second) << "f1 feature matched twice";
    EXPECT_TRUE(used2.insert(i2).second) << "f2 feature matched twice";
    const int p = scene.view1.truth[i1];
    if (p >= 0 && p == scene.view2.truth[i2]) ++quality.correct;
  }
  quality.total = static_cast<int>(matches.size());
  return quality;
}

void Print(const char* name, const Quality& q) {
  std::printf(
      "%-28s matches %4d correct %4d of %4d: precision %.3f recall %.3f\n",
      name, q.total, q.correct, q.expected, q.Precision(), q.Recall());
}

// The window the paper-mode tracker uses: 12% of the long image side.
constexpr double kWindowRadiusPx = 0.12 * kWidth;
// Camera at ~1 m: depths 0.5-2 m around it; the band covers the noise.
constexpr double kMinDepthM = 0.5, kMaxDepthM = 2.0, kBandPx = 4.0;

TEST(DocInitMatching, EpipolarSegmentsBeatTheWindowOnRepetitiveGround) {
  for (const uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    const Scene scene = MakeScene(seed);
    const InitMatchOptions options;
    const Quality guided = Evaluate(
        scene,
        MatchAlongEpipolarSegments(*scene.camera, *scene.view1.features,
                                   *scene.view2.features, scene.cam2_from_cam1,
                                   kMinDepthM, kMaxDepthM, kBandPx, options));
    const Quality window = Evaluate(
        scene, MatchInWindow(*scene.view1.features, *scene.view2.features,
                             kWindowRadiusPx, options));
    Print("epipolar segments", guided);
    Print("window", window);
    ASSERT_GT(guided.expected, 600);
    EXPECT_GE(guided.Precision(), 0.98);
    EXPECT_GE(guided.Recall(), 0.7);
    // Among ~10 look-alikes per window the ratio test rejects most features
    // and many of the rest pick a copy.
    EXPECT_LT(window.Recall(), 0.5 * guided.Recall());
    EXPECT_LT(window.Precision(), guided.Precision() - 0.1);
  }
}

// Also the tracker's wide default depth range: the segment crosses most of
// the image, yet it is still better than the window.
TEST(DocInitMatching, WideDepthRangeStillBeatsTheWindow) {
  const Scene scene = MakeScene(4);
  const InitMatchOptions options;
  const Quality guided = Evaluate(
      scene, MatchAlongEpipolarSegments(
                 *scene.camera, *scene.view1.features, *scene.view2.features,
                 scene.cam2_from_cam1, 0.2, 30.0, 6.0, options));
  const Quality window = Evaluate(
      scene, MatchInWindow(*scene.view1.features, *scene.view2.features,
                           kWindowRadiusPx, options));
  Print("epipolar segments 0.2-30 m", guided);
  Print("window", window);
  EXPECT_GT(guided.correct, 2 * window.correct);
  EXPECT_GT(guided.Precision(), window.Precision());
}

TEST(DocInitMatching, WrongMotionFindsFarFewerMatches) {
  const Scene scene = MakeScene(5);
  const InitMatchOptions options;
  const Quality right = Evaluate(
      scene,
      MatchAlongEpipolarSegments(*scene.camera, *scene.view1.features,
                                 *scene.view2.features, scene.cam2_from_cam1,
                                 kMinDepthM, kMaxDepthM, kBandPx, options));
  Rigid3d reversed = scene.cam2_from_cam1;
  reversed.translation = -reversed.translation;
  const Quality wrong = Evaluate(
      scene, MatchAlongEpipolarSegments(
                 *scene.camera, *scene.view1.features, *scene.view2.features,
                 reversed, kMinDepthM, kMaxDepthM, kBandPx, options));
  Print("true motion", right);
  Print("reversed motion", wrong);
  EXPECT_LT(wrong.total, right.total / 4);
  EXPECT_LT(wrong.correct, 5);
}

TEST(DocInitMatching, EmptyFeaturesGiveNoMatches) {
  const Scene scene = MakeScene(6);
  const auto empty = MakeFrameFeatures(*scene.camera, OrbFeatures(), {}, {});
  const InitMatchOptions options;
  const FrameFeatures& full = *scene.view1.features;
  EXPECT_TRUE(MatchInWindow(*empty, full, 50, options).empty());
  EXPECT_TRUE(MatchInWindow(full, *empty, 50, options).empty());
  EXPECT_TRUE(MatchInWindow(*empty, *empty, 50, options).empty());
  EXPECT_TRUE(MatchAlongEpipolarSegments(*scene.camera, *empty, full,
                                         scene.cam2_from_cam1, 0.5, 2, 4,
                                         options)
                  .empty());
  EXPECT_TRUE(MatchAlongEpipolarSegments(*scene.camera, full, *empty,
                                         scene.cam2_from_cam1, 0.5, 2, 4,
                                         options)
                  .empty());
}

// A point behind camera 2 for every depth gives no segment: no matches and
// no crash (e.g. a prediction that puts camera 2 40 m below the
// ground).
TEST(DocInitMatching, MotionThroughTheGroundGivesNoMatches) {
  const Scene scene = MakeScene(7);
  Rigid3d through = scene.cam2_from_cam1;
  through.translation.z() -= 40.0;
  EXPECT_TRUE(MatchAlongEpipolarSegments(
                  *scene.camera, *scene.view1.features, *scene.view2.features,
                  through, kMinDepthM, kMaxDepthM, kBandPx, InitMatchOptions())
                  .empty());
}

TEST(DocInitMatching, BadOptionsThrow) {
  const Scene scene = MakeScene(8);
  const FrameFeatures& f1 = *scene.view1.features;
  const FrameFeatures& f2 = *scene.view2.features;
  const SlamCamera& camera = *scene.camera;
  const Rigid3d& motion = scene.cam2_from_cam1;
  auto with = [](auto change) {
    InitMatchOptions options;
    change(&options);
    return options;
  };
  const std::vector<InitMatchOptions> bad = {
      with([](InitMatchOptions* o) { o->max_distance = 0; }),
      with([](InitMatchOptions* o) { o->max_distance = 257; }),
      with([](InitMatchOptions* o) { o->nn_ratio = 0.f; }),
      with([](InitMatchOptions* o) { o->nn_ratio = 1.5f; }),
      with([](InitMatchOptions* o) { o->histogram_bins = 0; }),
  };
  for (const InitMatchOptions& options : bad) {
    EXPECT_THROW(options.Check(), Error);
    EXPECT_THROW(MatchInWindow(f1, f2, 50, options), Error);
    EXPECT_THROW(
        MatchAlongEpipolarSegments(camera, f1, f2, motion, 0.5, 2, 4, options),
        Error);
  }
  const InitMatchOptions good;
  EXPECT_NO_THROW(good.Check());
  EXPECT_THROW(MatchInWindow(f1, f2, 0, good), Error);
  EXPECT_THROW(MatchInWindow(f1, f2, -3, good), Error);
  EXPECT_THROW(
      MatchAlongEpipolarSegments(camera, f1, f2, motion, 0, 2, 4, good), Error);
  EXPECT_THROW(
      MatchAlongEpipolarSegments(camera, f1, f2, motion, 2, 0.5, 4, good),
      Error);
  EXPECT_THROW(
      MatchAlongEpipolarSegments(camera, f1, f2, motion, 0.5, 2, 0, good),
      Error);
}

}  // namespace
}  // namespace dcslam
