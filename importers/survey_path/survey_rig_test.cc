#include "importers/survey_path/survey_rig.h"

#include <gtest/gtest.h>

#include <cmath>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/testing.h"
#include "colmap_ext/util/timestamp.h"

namespace dcslam {
namespace {

double Deg(double rad) { return rad * 180.0 / M_PI; }

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Deg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

Eigen::Vector3d Axis(const Rigid3d& a_from_cam, int i) {
  return a_from_cam.rotation * Eigen::Vector3d::Unit(i);
}

double SampleStd(const std::vector<double>& x) {
  double mean = 0.0, sq = 0.0;
  for (double v : x) mean += v;
  mean /= x.size();
  for (double v : x) sq += (v - mean) * (v - mean);
  return std::sqrt(sq / (x.size() - 1));
}

TEST(SurveyRig, DocCameraLooksDownWithinMisalignment) {
  const SurveyRigOptions o;
  const SurveyRig rig = CreateSurveyRig(o, 1);
  const Rigid3d walker_from_cam2 = rig.WalkerFromCam2();
  const double misalignment = RotationAngleDeg(Eigen::Quaterniond(
      Eigen::AngleAxisd(o.doc_yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(o.doc_pitch_deg * M_PI / 180,
                        Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(o.doc_roll_deg * M_PI / 180,
                        Eigen::Vector3d::UnitX())));
  const double tilt =
      AngleDeg(Axis(walker_from_cam2, 2), -Eigen::Vector3d::UnitZ());
  EXPECT_LE(tilt, misalignment + 1e-9);
  // Roll and pitch tip the optical axis, yaw only turns the image.
  EXPECT_NEAR(tilt, std::hypot(o.doc_roll_deg, o.doc_pitch_deg), 0.01);
  EXPECT_NEAR((walker_from_cam2.translation -
               Eigen::Vector3d(o.doc_forward_m, 0, -o.doc_below_m))
                  .norm(),
              0.0, 1e-12);

  // Perfect mount: x = walker right, image top (-y) = walker forward.
  SurveyRigOptions ideal;
  ideal.doc_roll_deg = ideal.doc_pitch_deg = ideal.doc_yaw_deg = 0.0;
  const Rigid3d ideal_from_cam2 = CreateSurveyRig(ideal, 1).WalkerFromCam2();
  EXPECT_LT(AngleDeg(Axis(ideal_from_cam2, 2), -Eigen::Vector3d::UnitZ()),
            1e-9);
  EXPECT_LT(AngleDeg(Axis(ideal_from_cam2, 0), -Eigen::Vector3d::UnitY()),
            1e-9);
  EXPECT_LT(AngleDeg(-Axis(ideal_from_cam2, 1), Eigen::Vector3d::UnitX()),
            1e-9);
}

TEST(SurveyRig, LocalizationCameraTiltAndStereo) {
  for (const double tilt : {0.0, 25.0, 60.0}) {
    SurveyRigOptions o;
    o.loc_tilt_deg = tilt;
    const SurveyRig rig = CreateSurveyRig(o, 1);
    const Eigen::Vector3d axis = Axis(rig.walker_from_cam0, 2);
    EXPECT_NEAR(Deg(std::asin(-axis.z())), tilt, 1e-9);  // Below horizon.
    EXPECT_NEAR(axis.y(), 0.0, 1e-12);
    EXPECT_GT(axis.x(), 0.0);  // Forward.
    EXPECT_LT(
        AngleDeg(Axis(rig.walker_from_cam0, 0), -Eigen::Vector3d::UnitY()),
        1e-9);
    EXPECT_LT(rig.walker_from_cam0.translation.norm(), 1e-15);

    EXPECT_EQ(rig.cam0_from_cam1.translation,
              Eigen::Vector3d(o.baseline_m, 0, 0));
    EXPECT_LT(RotationAngleDeg(rig.cam0_from_cam1.rotation), 1e-12);
    // cam1 sits to the walker's right.
    const Eigen::Vector3d c1 = rig.WalkerFromCam1().translation;
    EXPECT_NEAR(c1.y(), -o.baseline_m, 1e-12);
    EXPECT_NEAR(c1.x(), 0.0, 1e-12);
  }
}

TEST(SurveyRig, Intrinsics) {
  const SurveyRig rig = CreateSurveyRig(SurveyRigOptions(), 1);
  ASSERT_EQ(rig.loc_camera.model_id, CameraModelId::kPinhole);
  ASSERT_TRUE(rig.loc_camera.VerifyParams());
  EXPECT_NEAR(rig.loc_camera.params[0], 640.0, 1e-9);  // 90 deg over 1280.
  EXPECT_EQ(rig.loc_camera.params[2], 640.0);
  EXPECT_EQ(rig.loc_camera.params[3], 360.0);
  ASSERT_EQ(rig.doc_camera.model_id, CameraModelId::kOpenCV);
  ASSERT_TRUE(rig.doc_camera.VerifyParams());
  EXPECT_EQ(rig.doc_camera.width, 4096u);
  EXPECT_EQ(rig.doc_camera.height, 2160u);
  EXPECT_NEAR(rig.doc_camera.params[0], 2048.0 / std::tan(35.0 * M_PI / 180),
              1e-9);
  // Principal point a few pixels off centre; distortion mild.
  EXPECT_GT(std::abs(rig.doc_camera.params[2] - 2048.0), 1.0);
  EXPECT_LT(std::abs(rig.doc_camera.params[2] - 2048.0), 20.0);
  // The image corner projects back within 10% of its undistorted place.
  const Eigen::Vector2d corner(4096.0, 2160.0);
  const Eigen::Vector2d ray = rig.doc_camera.CamFromImg(corner);
  const Eigen::Vector2d ideal =
      (corner -
       Eigen::Vector2d(rig.doc_camera.params[2], rig.doc_camera.params[3]))
          .cwiseQuotient(Eigen::Vector2d(rig.doc_camera.params[0],
                                         rig.doc_camera.params[1]));
  EXPECT_GT((ray - ideal).norm(), 0.005);
  EXPECT_LT((ray - ideal).norm(), 0.1 * ideal.norm());
}

TEST(SurveyRig, SensorConfigsRoundTrip) {
  const SurveyRig rig = CreateSurveyRig(SurveyRigOptions(), 9);
  const Camera cam2 = rig.cam2_config.ToColmapCamera(rig.doc_camera.camera_id);
  ASSERT_EQ(cam2.model_id, CameraModelId::kOpenCV);
  ASSERT_EQ(cam2.params.size(), rig.doc_camera.params.size());
  for (size_t i = 0; i < cam2.params.size(); ++i) {
    EXPECT_NEAR(cam2.params[i], rig.doc_camera.params[i], 1e-9) << i;
  }
  EXPECT_EQ(cam2.width, rig.doc_camera.width);
  EXPECT_EQ(rig.cam2_config.intrinsics[2], rig.doc_camera.params[2] - 0.5);
  const Camera cam0 = rig.cam0_config.ToColmapCamera(1);
  ASSERT_EQ(cam0.model_id, CameraModelId::kPinhole);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(cam0.params[i], rig.loc_camera.params[i], 1e-9);
  }

  // cam2 carries the priors, never the truth.
  const SensorConfig& c2 = rig.cam2_config;
  EXPECT_EQ(c2.body_from_sensor.translation,
            rig.cam0_from_cam2_prior.translation);
  EXPECT_GT(
      (c2.body_from_sensor.translation - rig.cam0_from_cam2.translation).norm(),
      0.0);
  ASSERT_TRUE(c2.time_offset_prior_s && c2.time_offset_sigma_s &&
              c2.extrinsic_sigma_m && c2.extrinsic_sigma_deg);
  EXPECT_EQ(*c2.time_offset_prior_s, rig.time_offset_prior_s);
  EXPECT_EQ(*c2.extrinsic_sigma_deg, rig.options.extrinsic_sigma_deg);
  EXPECT_EQ(rig.cam0_config.rate_hz, 60.0);
  EXPECT_EQ(c2.rate_hz, 4.0);

  // Through sensor.yaml files and back.
  const std::string dir = CreateTestDir();
  const SensorConfig* configs[] = {&rig.cam0_config, &rig.cam1_config, &c2};
  for (int i = 0; i < 3; ++i) {
    const std::string path = dir + "/cam" + std::to_string(i) + ".yaml";
    WriteSensorYaml(path, *configs[i]);
    const SensorConfig back = ReadSensorYaml(path);
    EXPECT_LT((back.body_from_sensor.translation -
               configs[i]->body_from_sensor.translation)
                  .norm(),
              1e-12);
    EXPECT_LT(RotationAngleDeg(back.body_from_sensor.rotation.conjugate() *
                               configs[i]->body_from_sensor.rotation),
              1e-9);
    EXPECT_EQ(back.intrinsics, configs[i]->intrinsics);
    EXPECT_EQ(back.distortion_coefficients,
              configs[i]->distortion_coefficients);
    EXPECT_EQ(back.time_offset_prior_s, configs[i]->time_offset_prior_s);
  }
}

TEST(SurveyRig, PriorsMatchSigmas) {
  const SurveyRigOptions o;
  const int n = 600;
  std::vector<std::vector<double>> dt(3), dr(3);
  std::vector<double> dtime;
  for (int seed = 0; seed < n; ++seed) {
    const SurveyRig rig = CreateSurveyRig(o, seed);
    const Eigen::Vector3d t =
        rig.cam0_from_cam2_prior.translation - rig.cam0_from_cam2.translation;
    const Eigen::Vector3d r =
        LogSO3(Eigen::Quaterniond(rig.cam0_from_cam2_prior.rotation *
                                  rig.cam0_from_cam2.rotation.conjugate()));
    for (int i = 0; i < 3; ++i) {
      dt[i].push_back(t[i]);
      dr[i].push_back(Deg(r[i]));
    }
    dtime.push_back(rig.time_offset_prior_s - rig.time_offset_s);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(SampleStd(dt[i]), o.extrinsic_sigma_m,
                0.3 * o.extrinsic_sigma_m);
    EXPECT_NEAR(SampleStd(dr[i]), o.extrinsic_sigma_deg,
                0.3 * o.extrinsic_sigma_deg);
    std::cout << "axis " << i << ": translation std " << SampleStd(dt[i])
              << " m, rotation std " << SampleStd(dr[i]) << " deg\n";
  }
  EXPECT_NEAR(SampleStd(dtime), o.time_offset_sigma_s,
              0.3 * o.time_offset_sigma_s);
  std::cout << "time offset std " << SampleStd(dtime) << " s\n";

  // Same seed, same priors; different seeds differ.
  const SurveyRig a = CreateSurveyRig(o, 5), b = CreateSurveyRig(o, 5);
  EXPECT_EQ(a.cam0_from_cam2_prior.translation,
            b.cam0_from_cam2_prior.translation);
  EXPECT_EQ(a.time_offset_prior_s, b.time_offset_prior_s);
  EXPECT_NE(a.time_offset_prior_s, CreateSurveyRig(o, 6).time_offset_prior_s);
}

TEST(SurveyRig, LocalizationTimestamps) {
  const SurveyRigOptions o;
  const int64_t start = 1700000000000000000;
  const std::vector<int64_t> ts = LocalizationFrameTimestamps(o, start, 100.0);
  ASSERT_EQ(ts.size(), 6001u);
  EXPECT_EQ(ts.front(), start);
  EXPECT_EQ(ts.back(), start + 100 * kNanosPerSecond);
  for (size_t k = 1; k < ts.size(); ++k) {
    const int64_t d = ts[k] - ts[k - 1];
    EXPECT_TRUE(d == 16666666 || d == 16666667) << k << ": " << d;
    EXPECT_EQ(ts[k] - start, std::llround(k * 1e9 / 60.0));
  }
}

TEST(SurveyRig, DocumentationTimestamps) {
  const SurveyRigOptions o;
  const int64_t start = 1700000000000000000;
  const double duration = 120.0;
  const int64_t end = start + static_cast<int64_t>(duration * 1e9);
  const int64_t offset = std::llround(o.time_offset_s * 1e9);
  const auto frames = DocumentationFrameTimes(o, start, duration, 11);
  ASSERT_GE(frames.size(), 479u);
  ASSERT_LE(frames.size(), 481u);
  std::vector<double> jitter;
  for (size_t k = 0; k < frames.size(); ++k) {
    const DocumentationFrameTime& f = frames[k];
    EXPECT_GE(f.true_localization_time_ns, start);
    EXPECT_LE(f.true_localization_time_ns, end);
    if (k > 0) {
      // Nominal rate on the camera clock (frames are only ever dropped at
      // the ends, so consecutive ones are one period apart).
      EXPECT_EQ(f.timestamp_ns - frames[k - 1].timestamp_ns, 250000000);
      EXPECT_GT(f.true_localization_time_ns,
                frames[k - 1].true_localization_time_ns);
    }
    const int64_t j = f.true_localization_time_ns - f.timestamp_ns - offset;
    EXPECT_LE(std::abs(j), std::llround(4 * o.time_jitter_sigma_s * 1e9));
    jitter.push_back(j * 1e-9);
  }
  EXPECT_NEAR(SampleStd(jitter), o.time_jitter_sigma_s,
              0.15 * o.time_jitter_sigma_s);
  std::cout << frames.size() << " frames, jitter std " << SampleStd(jitter)
            << " s\n";

  // The phase against the localization clock depends on the seed.
  const auto other = DocumentationFrameTimes(o, start, duration, 12);
  EXPECT_NE(other.front().timestamp_ns % 250000000,
            frames.front().timestamp_ns % 250000000);
  EXPECT_EQ(DocumentationFrameTimes(o, start, duration, 11).back().timestamp_ns,
            frames.back().timestamp_ns);

  // No jitter: true time = timestamp + offset exactly.
  SurveyRigOptions exact = o;
  exact.time_jitter_sigma_s = 0.0;
  for (const auto& f : DocumentationFrameTimes(exact, start, 10.0, 3)) {
    EXPECT_EQ(f.true_localization_time_ns, f.timestamp_ns + offset);
  }
}

TEST(SurveyRig, CheckRejectsBadOptions) {
  auto rejects = [](auto modify) {
    SurveyRigOptions o;
    modify(o);
    EXPECT_THROW(CreateSurveyRig(o, 0), Error);
  };
  rejects([](SurveyRigOptions& o) { o.loc_width = 0; });
  rejects([](SurveyRigOptions& o) { o.loc_hfov_deg = 180; });
  rejects([](SurveyRigOptions& o) { o.baseline_m = 0; });
  rejects([](SurveyRigOptions& o) { o.loc_rate_hz = 0; });
  rejects([](SurveyRigOptions& o) { o.loc_tilt_deg = 70; });
  rejects([](SurveyRigOptions& o) { o.loc_tilt_deg = -5; });
  rejects([](SurveyRigOptions& o) { o.doc_k1 = -1.5; });
  rejects([](SurveyRigOptions& o) { o.doc_roll_deg = 20; });
  rejects([](SurveyRigOptions& o) { o.time_jitter_sigma_s = -0.001; });
  rejects([](SurveyRigOptions& o) { o.time_jitter_sigma_s = 0.1; });
  rejects([](SurveyRigOptions& o) { o.extrinsic_sigma_m = 0; });
  rejects([](SurveyRigOptions& o) { o.time_offset_sigma_s = -1; });
  EXPECT_THROW(LocalizationFrameTimestamps(SurveyRigOptions(), 0, -1.0), Error);
  EXPECT_NO_THROW(SurveyRigOptions().Check());
}

}  // namespace
}  // namespace dcslam
