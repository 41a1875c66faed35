// The localization SLAM on the tiny simulated survey (CTest fixture): it
// tracks, is accurate against ground truth, reproducible in deterministic
// mode, survives injected tracking loss with sub-maps, and warns on bad
// input instead of crashing.
#include "slam_frontend/localization/localization_mapper.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "benchmarks/trajectory_eval/trajectory_eval.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/localization/localization_input.h"
#include "slam_frontend/localization/vocabulary_training.h"

namespace dcslam {
namespace {

class LocalizationMapperTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* path = std::getenv("DCSLAM_TINY_SURVEY");
    if (path == nullptr || !ExistsDir(path)) return;
    DatasetOptions options;
    options.require_stereo = true;
    dataset_ = new Dataset(LoadDataset(path, options));
    vocabulary_ = new Vocabulary(Vocabulary::Load(DefaultVocabularyPath()));
  }
  static void TearDownTestSuite() {
    delete dataset_;
    delete vocabulary_;
    dataset_ = nullptr;
    vocabulary_ = nullptr;
  }
  void SetUp() override {
    if (dataset_ == nullptr) {
      GTEST_SKIP() << "DCSLAM_TINY_SURVEY not set or missing (run through "
                      "ctest, which renders the fixture)";
    }
  }

  LocalizationMapperOptions Options(bool deterministic) const {
    LocalizationMapperOptions options;
    options.deterministic = deterministic;
    options.show_progress = false;
    const Camera left = dataset_->cam0->sensor.ToColmapCamera(1);
    ResolveForCamera(static_cast<int>(left.width),
                     static_cast<int>(left.height),
                     LocalizationFrameRate(*dataset_), &options);
    return options;
  }

  std::vector<StereoImagePair> Pairs(std::vector<std::string>* warnings) {
    return PairStereoImages(*dataset_, 1000000, warnings);
  }

  LocalizationRun Run(const std::vector<StereoImagePair>& pairs,
                      const LocalizationMapperOptions& options) {
    const auto camera = MakeSlamCamera(
        dataset_->cam0->sensor.ToColmapCamera(1), LeftFromRight(*dataset_),
        options.extractor, options.close_depth_baselines);
    return RunLocalizationMapper(pairs, camera, *vocabulary_, options);
  }

  TrajectoryEvalResult Evaluate(const LocalizationRun& run) const {
    return EvaluateTrajectory(run.TrackedPoses(), dataset_->groundtruth_cam0,
                              TrajectoryEvalOptions());
  }

  static Dataset* dataset_;
  static Vocabulary* vocabulary_;
};

Dataset* LocalizationMapperTest::dataset_ = nullptr;
Vocabulary* LocalizationMapperTest::vocabulary_ = nullptr;

double TrackedFraction(const LocalizationRun& run) {
  return run.report.at("tracked_fraction").AsDouble();
}

TEST_F(LocalizationMapperTest, TracksTheSurveyAccurately) {
  std::vector<std::string> warnings;
  const LocalizationRun run = Run(Pairs(&warnings), Options(true));
  const TrajectoryEvalResult eval = Evaluate(run);
  std::printf("tracked %.3f, keyframes %ld, ATE %.4f m over %.2f m (%.3f%%)\n",
              TrackedFraction(run), run.report.at("num_keyframes").AsInt(),
              eval.ate_translation_m.rmse, eval.path_length_m,
              eval.ate_rmse_percent_of_path());
  EXPECT_GE(TrackedFraction(run), 0.95);
  EXPECT_LT(eval.ate_rmse_percent_of_path(), 1.0);
  EXPECT_EQ(run.report.at("num_submaps").AsInt(), 1);
}

TEST_F(LocalizationMapperTest, DeterministicModeIsReproducible) {
  std::vector<std::string> warnings;
  std::vector<StereoImagePair> pairs = Pairs(&warnings);
  pairs.resize(std::min<size_t>(pairs.size(), 120));
  const LocalizationRun a = Run(pairs, Options(true));
  const LocalizationRun b = Run(pairs, Options(true));
  const auto pa = a.TrackedPoses();
  const auto pb = b.TrackedPoses();
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_GT(pa.size(), 100u);
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].timestamp_ns, pb[i].timestamp_ns);
    EXPECT_EQ(pa[i].world_from_cam.translation,
              pb[i].world_from_cam.translation);
    EXPECT_EQ(pa[i].world_from_cam.rotation.coeffs(),
              pb[i].world_from_cam.rotation.coeffs());
  }
  EXPECT_EQ(a.report.at("num_keyframes").Dump(),
            b.report.at("num_keyframes").Dump());
  EXPECT_EQ(a.report.at("num_landmarks").Dump(),
            b.report.at("num_landmarks").Dump());
}

TEST_F(LocalizationMapperTest, ThreadedModeTracks) {
  std::vector<std::string> warnings;
  const LocalizationRun run = Run(Pairs(&warnings), Options(false));
  const TrajectoryEvalResult eval = Evaluate(run);
  std::printf("threaded: tracked %.3f, ATE %.3f%%, real-time factor %.3f\n",
              TrackedFraction(run), eval.ate_rmse_percent_of_path(),
              run.report.at("real_time_factor").AsDouble());
  EXPECT_GE(TrackedFraction(run), 0.95);
  EXPECT_LT(eval.ate_rmse_percent_of_path(), 1.0);
}

// Black frames cut tracking. A short gap gives a registered sub-map whose
// trajectory continues; a long one a private sub-map with a break.
TEST_F(LocalizationMapperTest, InjectedLossSpawnsSubMaps) {
  const std::string dir = CreateTestDir();
  const std::string black = JoinPaths(dir, "black.png");
  cv::imwrite(
      black,
      cv::Mat::zeros(static_cast<int>(dataset_->cam0->sensor.height),
                     static_cast<int>(dataset_->cam0->sensor.width), CV_8UC1));
  std::vector<std::string> warnings;
  std::vector<StereoImagePair> pairs = Pairs(&warnings);
  ASSERT_GT(pairs.size(), 250u);
  const LocalizationMapperOptions options = Options(true);
  const int registration_gap = options.tracking.max_registration_gap_frames;
  for (size_t i = 80; i < 84; ++i)
    pairs[i].left_path = pairs[i].right_path = black;
  const size_t long_start = 170;
  const size_t long_end = long_start + registration_gap + 10;
  for (size_t i = long_start; i < long_end; ++i) {
    pairs[i].left_path = pairs[i].right_path = black;
  }
  const LocalizationRun run = Run(pairs, options);
  std::printf("sub-maps %ld registered %ld private %ld lost %ld\n",
              run.report.at("num_submaps").AsInt(),
              run.report.at("num_registered_submaps").AsInt(),
              run.report.at("num_private_submaps").AsInt(),
              run.report.at("num_lost").AsInt());
  EXPECT_GE(run.report.at("num_registered_submaps").AsInt(), 1);
  EXPECT_GE(run.report.at("num_private_submaps").AsInt(), 1);
  EXPECT_EQ(run.report.at("num_lost").AsInt(),
            static_cast<int64_t>(4 + long_end - long_start));
  for (size_t i = 80; i < 84; ++i) EXPECT_FALSE(run.frames[i].tracked);
  EXPECT_TRUE(run.frames[84].tracked);

  // Lost spans are holes in the trajectory, never interpolated.
  const Trajectory trajectory = run.ToTrajectory();
  Rigid3d pose;
  EXPECT_FALSE(trajectory.Interpolate(pairs[82].timestamp_ns, &pose));
  EXPECT_TRUE(trajectory.Interpolate(
      (pairs[40].timestamp_ns + pairs[41].timestamp_ns) / 2, &pose));

  // The constant-velocity bridge keeps the trajectory continuous: aligned
  // on the frames before the gap, the first frame after it is close.
  std::vector<TimedPose> before_gap;
  for (const TimedPose& p : run.TrackedPoses()) {
    if (p.timestamp_ns < pairs[80].timestamp_ns) before_gap.push_back(p);
  }
  const TrajectoryEvalResult before = EvaluateTrajectory(
      before_gap, dataset_->groundtruth_cam0, TrajectoryEvalOptions());
  const Eigen::Vector3d bridged =
      before.reference_from_estimate *
      run.frames[84].CamFromWorld().Inverse().translation;
  Eigen::Vector3d truth = Eigen::Vector3d::Constant(1e9);
  for (const TimedPose& p : dataset_->groundtruth_cam0) {
    if (p.timestamp_ns == pairs[84].timestamp_ns)
      truth = p.world_from_cam.translation;
  }
  std::printf("bridge error after 4 lost frames: %.4f m\n",
              (bridged - truth).norm());
  EXPECT_LT((bridged - truth).norm(), 0.1);

  // The registered part (before the long gap) stays continuous and accurate.
  std::vector<TimedPose> registered;
  for (const TimedPose& p : run.TrackedPoses()) {
    if (p.timestamp_ns < pairs[long_start].timestamp_ns)
      registered.push_back(p);
  }
  const TrajectoryEvalResult eval = EvaluateTrajectory(
      registered, dataset_->groundtruth_cam0, TrajectoryEvalOptions());
  std::printf("registered part: ATE %.4f m (%.3f%% of %.2f m)\n",
              eval.ate_translation_m.rmse, eval.ate_rmse_percent_of_path(),
              eval.path_length_m);
  EXPECT_LT(eval.ate_rmse_percent_of_path(), 2.0);
}

TEST_F(LocalizationMapperTest, BadInputWarnsInsteadOfCrashing) {
  const std::string dir = CreateTestDir();
  const std::string small = JoinPaths(dir, "small.png");
  cv::imwrite(small, cv::Mat(10, 10, CV_8UC1, cv::Scalar(128)));
  // Mismatched stereo timestamps: shift a few right images by 5 ms.
  Dataset shifted = *dataset_;
  for (size_t i = 50; i < 53; ++i)
    shifted.cam1->images[i].timestamp_ns += 5000000;
  std::vector<std::string> warnings;
  std::vector<StereoImagePair> pairs =
      PairStereoImages(shifted, 1000000, &warnings);
  EXPECT_GE(warnings.size(), 2u);
  for (size_t i = 50; i < 53; ++i) EXPECT_TRUE(pairs[i].right_path.empty());
  pairs.resize(std::min<size_t>(pairs.size(), 140));
  pairs[60].right_path.clear();                                // Missing right.
  pairs[70].left_path = JoinPaths(dir, "does_not_exist.png");  // Unreadable.
  pairs[80].right_path = small;                                // Wrong size.
  const LocalizationRun run = Run(pairs, Options(true));
  EXPECT_GE(run.warnings.size(), 2u);
  for (const std::string& w : run.warnings)
    std::printf("warning: %s\n", w.c_str());
  EXPECT_FALSE(run.frames[70].tracked);
  EXPECT_GE(TrackedFraction(run), 0.9);
}

}  // namespace
}  // namespace dcslam
