#include "importers/survey_path/survey_rig.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/check.h"
#include "importers/survey_path/survey_path.h"

namespace dcslam {
namespace {

constexpr uint64_t kPriorStream = 2;
constexpr uint64_t kClockStream = 3;

double DegToRad(double deg) { return deg * M_PI / 180.0; }

Eigen::Matrix3d Columns(const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                        const Eigen::Vector3d& z) {
  Eigen::Matrix3d m;
  m << x, y, z;
  return m;
}

Rigid3d WalkerFromCam0(const SurveyRigOptions& o) {
  // Level: optical axis forward, image x to the walker's right, y down.
  const Eigen::Matrix3d level =
      Columns(-Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ(),
              Eigen::Vector3d::UnitX());
  // A positive turn about walker y takes the forward axis below the horizon.
  const Eigen::AngleAxisd tilt(DegToRad(o.loc_tilt_deg),
                               Eigen::Vector3d::UnitY());
  return Rigid3d(Eigen::Quaterniond(tilt.toRotationMatrix() * level),
                 Eigen::Vector3d::Zero());
}

Rigid3d WalkerFromCam2(const SurveyRigOptions& o) {
  // Straight down, image top forward: x = right, y = back, z = down.
  const Eigen::Matrix3d nominal =
      Columns(-Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitX(),
              -Eigen::Vector3d::UnitZ());
  const Eigen::Quaterniond misalignment =
      Eigen::AngleAxisd(DegToRad(o.doc_yaw_deg), Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(DegToRad(o.doc_pitch_deg), Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(DegToRad(o.doc_roll_deg), Eigen::Vector3d::UnitX());
  return Rigid3d((misalignment * Eigen::Quaterniond(nominal)).normalized(),
                 Eigen::Vector3d(o.doc_forward_m, 0.0, -o.doc_below_m));
}

Camera MakeLocCamera(const SurveyRigOptions& o) {
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = o.loc_width;
  camera.height = o.loc_height;
  camera.has_prior_focal_length = true;
  const double f = 0.5 * o.loc_width / std::tan(0.5 * DegToRad(o.loc_hfov_deg));
  camera.params = {f, f, 0.5 * o.loc_width, 0.5 * o.loc_height};
  return camera;
}

Camera MakeDocCamera(const SurveyRigOptions& o) {
  Camera camera;
  camera.camera_id = 2;
  camera.model_id = CameraModelId::kOpenCV;
  camera.width = o.doc_width;
  camera.height = o.doc_height;
  camera.has_prior_focal_length = true;
  const double fx =
      0.5 * o.doc_width / std::tan(0.5 * DegToRad(o.doc_hfov_deg));
  camera.params = {fx,
                   fx * o.doc_fy_over_fx,
                   0.5 * o.doc_width + o.doc_cx_offset_px,
                   0.5 * o.doc_height + o.doc_cy_offset_px,
                   o.doc_k1,
                   o.doc_k2,
                   o.doc_p1,
                   o.doc_p2};
  return camera;
}

// Radial distortion r (1 + k1 r^2 + k2 r^4) must increase out to the image
// corner, or the model folds the image onto itself.
bool RadialDistortionMonotonic(const SurveyRigOptions& o) {
  const double tan_half = std::tan(0.5 * DegToRad(o.doc_hfov_deg));
  const double aspect = static_cast<double>(o.doc_height) / o.doc_width;
  const double r_corner = tan_half * std::sqrt(1.0 + aspect * aspect) * 1.1;
  for (int i = 1; i <= 100; ++i) {
    const double r2 = std::pow(r_corner * i / 100.0, 2);
    if (1.0 + 3.0 * o.doc_k1 * r2 + 5.0 * o.doc_k2 * r2 * r2 <= 0.0) {
      return false;
    }
  }
  return true;
}

SensorConfig MakeConfig(const Camera& camera, const Rigid3d& cam0_from_cam,
                        double rate_hz, const std::string& comment) {
  SensorConfig config = SensorConfig::FromColmapCamera(camera);
  config.comment = comment;
  config.body_from_sensor = cam0_from_cam;
  config.rate_hz = rate_hz;
  return config;
}

}  // namespace

void SurveyRigOptions::Check() const {
  DCSLAM_CHECK(
      loc_width > 0 && loc_height > 0 && doc_width > 0 && doc_height > 0,
      "SurveyRig: image sizes must be positive (loc "
          << loc_width << "x" << loc_height << ", doc " << doc_width << "x"
          << doc_height << ")");
  DCSLAM_CHECK(loc_hfov_deg > 10 && loc_hfov_deg < 150,
               "SurveyRig.loc_hfov_deg must be in (10, 150) (got "
                   << loc_hfov_deg << ")");
  DCSLAM_CHECK(doc_hfov_deg > 10 && doc_hfov_deg < 120,
               "SurveyRig.doc_hfov_deg must be in (10, 120) (got "
                   << doc_hfov_deg << ")");
  DCSLAM_CHECK(
      baseline_m > 0 && baseline_m <= 1.0,
      "SurveyRig.baseline_m must be in (0, 1] (got " << baseline_m << ")");
  DCSLAM_CHECK(loc_rate_hz > 0 && loc_rate_hz <= 1000 && doc_rate_hz > 0 &&
                   doc_rate_hz <= 1000,
               "SurveyRig: frame rates must be in (0, 1000] Hz (got "
                   << loc_rate_hz << ", " << doc_rate_hz << ")");
  DCSLAM_CHECK(
      loc_tilt_deg >= 0 && loc_tilt_deg <= 60,
      "SurveyRig.loc_tilt_deg must be in [0, 60] (got " << loc_tilt_deg << ")");
  DCSLAM_CHECK(doc_fy_over_fx > 0.9 && doc_fy_over_fx < 1.1,
               "SurveyRig.doc_fy_over_fx must be in (0.9, 1.1)");
  DCSLAM_CHECK(std::abs(doc_cx_offset_px) < 0.25 * doc_width &&
                   std::abs(doc_cy_offset_px) < 0.25 * doc_height,
               "SurveyRig: doc principal point offset is too large");
  DCSLAM_CHECK(std::abs(doc_p1) < 0.05 && std::abs(doc_p2) < 0.05 &&
                   RadialDistortionMonotonic(*this),
               "SurveyRig: doc distortion (k1 " << doc_k1 << ", k2 " << doc_k2
                                                << ") folds the image");
  DCSLAM_CHECK(doc_below_m >= 0 && std::abs(doc_forward_m) <= 2.0,
               "SurveyRig: doc mount offset out of range");
  DCSLAM_CHECK(std::abs(doc_roll_deg) <= 10 && std::abs(doc_pitch_deg) <= 10 &&
                   std::abs(doc_yaw_deg) <= 10,
               "SurveyRig: doc misalignment angles must be within 10 deg");
  DCSLAM_CHECK(std::abs(time_offset_s) <= 3600,
               "SurveyRig.time_offset_s must be within an hour (got "
                   << time_offset_s << ")");
  DCSLAM_CHECK(
      time_jitter_sigma_s >= 0 && 4.0 * time_jitter_sigma_s < 0.5 / doc_rate_hz,
      "SurveyRig.time_jitter_sigma_s must be >= 0 and 4 sigma < "
      "half a documentation frame period (got "
          << time_jitter_sigma_s << ")");
  // sensor.yaml requires positive sigmas.
  DCSLAM_CHECK(extrinsic_sigma_m > 0 && extrinsic_sigma_deg > 0 &&
                   time_offset_sigma_s > 0,
               "SurveyRig: prior sigmas must be > 0 (got "
                   << extrinsic_sigma_m << " m, " << extrinsic_sigma_deg
                   << " deg, " << time_offset_sigma_s << " s)");
}

SurveyRig CreateSurveyRig(const SurveyRigOptions& options, uint64_t seed) {
  options.Check();
  SurveyRig rig;
  rig.options = options;
  rig.loc_camera = MakeLocCamera(options);
  rig.doc_camera = MakeDocCamera(options);
  rig.walker_from_cam0 = WalkerFromCam0(options);
  rig.cam0_from_cam1 = Rigid3d(Eigen::Quaterniond::Identity(),
                               Eigen::Vector3d(options.baseline_m, 0.0, 0.0));
  rig.cam0_from_cam2 = rig.walker_from_cam0.Inverse() * WalkerFromCam2(options);
  rig.time_offset_s = options.time_offset_s;

  SeededRandom rng(seed, kPriorStream);
  const double sigma_rad = DegToRad(options.extrinsic_sigma_deg);
  Eigen::Vector3d delta_t, delta_r;
  for (int i = 0; i < 3; ++i)
    delta_t[i] = options.extrinsic_sigma_m * rng.Normal();
  for (int i = 0; i < 3; ++i) delta_r[i] = sigma_rad * rng.Normal();
  rig.cam0_from_cam2_prior =
      Rigid3d((ExpSO3(delta_r) * rig.cam0_from_cam2.rotation).normalized(),
              rig.cam0_from_cam2.translation + delta_t);
  rig.time_offset_prior_s =
      options.time_offset_s + options.time_offset_sigma_s * rng.Normal();

  rig.cam0_config = MakeConfig(rig.loc_camera, Rigid3d(), options.loc_rate_hz,
                               "localization left (rectified)");
  rig.cam1_config =
      MakeConfig(rig.loc_camera, rig.cam0_from_cam1, options.loc_rate_hz,
                 "localization right (rectified)");
  rig.cam2_config =
      MakeConfig(rig.doc_camera, rig.cam0_from_cam2_prior, options.doc_rate_hz,
                 "documentation (T_BS and time offset are priors)");
  SensorConfig& c2 = rig.cam2_config;
  c2.time_offset_prior_s = rig.time_offset_prior_s;
  c2.time_offset_sigma_s = options.time_offset_sigma_s;
  c2.extrinsic_sigma_m = options.extrinsic_sigma_m;
  c2.extrinsic_sigma_deg = options.extrinsic_sigma_deg;
  rig.cam0_config.Check("SurveyRig cam0");
  rig.cam1_config.Check("SurveyRig cam1");
  c2.Check("SurveyRig cam2");
  return rig;
}

namespace {

// start + round(k * 1e9 / rate): one rounding per frame, so no drift.
int64_t FrameOffsetNs(int64_t k, double rate_hz) {
  return std::llround(static_cast<double>(k) * 1e9 / rate_hz);
}

}  // namespace

std::vector<int64_t> LocalizationFrameTimestamps(
    const SurveyRigOptions& options, int64_t start_ns, double duration_s) {
  options.Check();
  DCSLAM_CHECK(duration_s >= 0,
               "SurveyRig: duration must be >= 0 (got " << duration_s << ")");
  const int64_t count =
      static_cast<int64_t>(std::floor(duration_s * options.loc_rate_hz + 1e-9));
  std::vector<int64_t> stamps;
  stamps.reserve(count + 1);
  for (int64_t k = 0; k <= count; ++k) {
    stamps.push_back(start_ns + FrameOffsetNs(k, options.loc_rate_hz));
  }
  return stamps;
}

std::vector<DocumentationFrameTime> DocumentationFrameTimes(
    const SurveyRigOptions& options, int64_t loc_start_ns, double duration_s,
    uint64_t seed) {
  options.Check();
  DCSLAM_CHECK(duration_s >= 0,
               "SurveyRig: duration must be >= 0 (got " << duration_s << ")");
  SeededRandom rng(seed, kClockStream);
  const double period_s = 1.0 / options.doc_rate_hz;
  const int64_t offset_ns = std::llround(options.time_offset_s * 1e9);
  const int64_t end_ns = loc_start_ns + std::llround(duration_s * 1e9);
  // The first frame lands a random fraction of a period into the survey.
  const int64_t phase_ns = std::llround(rng.Uniform(0.0, period_s) * 1e9);
  const int64_t clock_start_ns = loc_start_ns - offset_ns + phase_ns;
  const double clip_s = 4.0 * options.time_jitter_sigma_s;

  std::vector<DocumentationFrameTime> frames;
  for (int64_t k = 0;; ++k) {
    DocumentationFrameTime frame;
    frame.timestamp_ns = clock_start_ns + FrameOffsetNs(k, options.doc_rate_hz);
    const double jitter_s =
        std::clamp(options.time_jitter_sigma_s * rng.Normal(), -clip_s, clip_s);
    frame.true_localization_time_ns =
        frame.timestamp_ns + offset_ns + std::llround(jitter_s * 1e9);
    if (frame.timestamp_ns + offset_ns - std::llround(clip_s * 1e9) > end_ns) {
      break;
    }
    if (frame.true_localization_time_ns >= loc_start_ns &&
        frame.true_localization_time_ns <= end_ns) {
      frames.push_back(frame);
    }
  }
  return frames;
}

}  // namespace dcslam
