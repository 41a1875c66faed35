// The simulated dual-camera rig: a forward, downward-tilted rectified stereo
// pair for localization (cam0 left, cam1 right) and a downward-looking
// high-resolution documentation camera (cam2) on its own clock.
//
// Frames: walker x forward, y left, z up (see survey_path.h), origin at the
// cam0 centre. Camera frames are COLMAP's: x right, y down, z forward.
// cam2 looks straight down with its image top towards the walking
// direction (x = walker right, y = walker back, z = walker down), up to a
// small true mounting misalignment.
//
// Clock: documentation timestamp + time_offset_s (+ per-frame jitter) = the
// frame's true capture time on the localization clock.
#pragma once

#include <cstdint>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/sensor/camera.h"
#include "importers/dataset/sensor_config.h"

namespace dcslam {

struct SurveyRigOptions {
  // Localization stereo: rectified pinhole, principal point at the centre.
  int loc_width = 1280;
  int loc_height = 720;
  double loc_hfov_deg = 90.0;
  double baseline_m = 0.063;
  double loc_rate_hz = 60.0;
  double loc_tilt_deg = 25.0;  // Optical axis below the horizon, [0, 60].

  // Documentation camera: COLMAP OPENCV, mild realistic distortion.
  int doc_width = 4096;
  int doc_height = 2160;
  double doc_hfov_deg = 70.0;
  double doc_fy_over_fx = 1.0004;
  double doc_cx_offset_px = 6.3;  // Principal point minus image centre.
  double doc_cy_offset_px = -4.1;
  double doc_k1 = -0.08;
  double doc_k2 = 0.02;
  double doc_p1 = 4e-4;
  double doc_p2 = -2.5e-4;
  double doc_rate_hz = 4.0;
  double doc_forward_m = 0.2;  // Mount offset from cam0 along walker x.
  double doc_below_m = 0.25;   // ... and down along walker -z.
  // True mounting misalignment about the walker x, y and z axes.
  double doc_roll_deg = 1.2;
  double doc_pitch_deg = -0.8;
  double doc_yaw_deg = 1.5;

  // Documentation clock.
  double time_offset_s = 0.3;          // timestamp + offset = loc. time.
  double time_jitter_sigma_s = 0.004;  // Per frame, clipped at 4 sigma.

  // Prior uncertainty written to cam2/sensor.yaml (per axis).
  double extrinsic_sigma_m = 0.01;
  double extrinsic_sigma_deg = 1.0;
  double time_offset_sigma_s = 0.1;

  void Check() const;
};

struct SurveyRig {
  SurveyRigOptions options;
  Camera loc_camera;  // PINHOLE, camera_id 1; both stereo cameras.
  Camera doc_camera;  // OPENCV, camera_id 2.

  Rigid3d walker_from_cam0;
  Rigid3d cam0_from_cam1;      // translation (baseline, 0, 0).
  Rigid3d cam0_from_cam2;      // Truth.
  double time_offset_s = 0.0;  // Truth.

  // What the operator knows: truth perturbed with the option sigmas.
  // Rotation prior = Exp(delta) * truth rotation, delta in cam0 axes.
  Rigid3d cam0_from_cam2_prior;
  double time_offset_prior_s = 0.0;

  // Ready for camN/sensor.yaml (T_BS = cam0_from_camN; cam2 carries the
  // priors, never the truth, plus their sigmas).
  SensorConfig cam0_config;
  SensorConfig cam1_config;
  SensorConfig cam2_config;

  Rigid3d WalkerFromCam1() const { return walker_from_cam0 * cam0_from_cam1; }
  Rigid3d WalkerFromCam2() const { return walker_from_cam0 * cam0_from_cam2; }
};

// Throws dcslam::Error if the options are invalid.
SurveyRig CreateSurveyRig(const SurveyRigOptions& options, uint64_t seed);

// Localization frames start_ns + round(k * 1e9 / loc_rate_hz) for every k
// with k / rate <= duration_s.
std::vector<int64_t> LocalizationFrameTimestamps(
    const SurveyRigOptions& options, int64_t start_ns, double duration_s);

struct DocumentationFrameTime {
  int64_t timestamp_ns = 0;               // Camera's own clock.
  int64_t true_localization_time_ns = 0;  // timestamp + offset + jitter.
};

// Documentation frames at the camera's nominal rate on its own clock, with a
// seeded phase relative to the localization frames. Only frames whose true
// time lies in [loc_start_ns, loc_start_ns + duration_s] are kept.
std::vector<DocumentationFrameTime> DocumentationFrameTimes(
    const SurveyRigOptions& options, int64_t loc_start_ns, double duration_s,
    uint64_t seed);

}  // namespace dcslam
