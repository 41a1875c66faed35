// A rectified stereo (or monocular) pinhole camera for the SLAM optimizers,
// plus the double-precision projection and ORB-SLAM chi2 used to classify
// observations. The autodiff residuals in cost_functions.cc use the same model.
#pragma once

#include <Eigen/Core>

#include "slam_frontend/optimization/observation.h"

namespace dcslam {

// COLMAP pixel convention (top-left pixel centre at (0.5, 0.5)), undistorted.
// baseline_m > 0 for stereo: the right camera is the left one shifted by
// +baseline along x, so u_right = u_left - fx * baseline / z. 0 = monocular.
struct StereoCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0, baseline_m = 0;

  void Check() const;
  bool IsStereo() const { return baseline_m > 0; }
  // fx * baseline (ORB-SLAM's "bf"), in pixels * metres.
  double FocalBaseline() const { return fx * baseline_m; }
};

// Throws dcslam::Error for a non-finite observation, inv_sigma2 <= 0, or a
// stereo observation (u_right >= 0) on a monocular camera.
void CheckObservation(const StereoCamera& camera, const Observation& obs);

// Unscaled reprojection error e = measurement - projection (2 or 3 entries;
// the third is only meaningful for stereo observations). point_cam.z() must
// be non-zero.
Eigen::Vector3d ReprojectionError(const StereoCamera& camera,
                                  const Observation& obs,
                                  const Eigen::Vector3d& point_cam);

// ORB-SLAM chi2 = inv_sigma2 * |e|^2 over 2 (mono) or 3 (stereo) entries.
double ObservationChi2(const StereoCamera& camera, const Observation& obs,
                       const Eigen::Vector3d& point_cam);

// True if the observation is an outlier: point behind the camera (z <= 0) or
// chi2 above chi2_mono / chi2_stereo.
bool IsOutlierObservation(const StereoCamera& camera, const Observation& obs,
                          const Eigen::Vector3d& point_cam, double chi2_mono,
                          double chi2_stereo);

}  // namespace dcslam
