#include "slam_frontend/optimization/stereo_camera.h"

#include <cmath>

#include "colmap_ext/util/check.h"

namespace dcslam {

void StereoCamera::Check() const {
  DCSLAM_CHECK(std::isfinite(fx) && fx > 0 && std::isfinite(fy) && fy > 0,
               "StereoCamera: focal lengths must be positive, got fx="
                   << fx << " fy=" << fy);
  DCSLAM_CHECK(std::isfinite(cx) && std::isfinite(cy),
               "StereoCamera: principal point must be finite, got cx="
                   << cx << " cy=" << cy);
  DCSLAM_CHECK(std::isfinite(baseline_m) && baseline_m >= 0,
               "StereoCamera: baseline_m must be >= 0 (0 = monocular), got "
                   << baseline_m);
}

void CheckObservation(const StereoCamera& camera, const Observation& obs) {
  DCSLAM_CHECK(obs.uv.allFinite() && std::isfinite(obs.u_right),
               "Observation: non-finite pixel (" << obs.uv.transpose() << ", "
                                                 << obs.u_right << ")");
  DCSLAM_CHECK(
      std::isfinite(obs.inv_sigma2) && obs.inv_sigma2 > 0,
      "Observation: inv_sigma2 must be positive, got " << obs.inv_sigma2);
  DCSLAM_CHECK(!obs.IsStereo() || camera.IsStereo(),
               "Observation: stereo observation (u_right="
                   << obs.u_right << ") but the camera has no baseline");
}

Eigen::Vector3d ReprojectionError(const StereoCamera& camera,
                                  const Observation& obs,
                                  const Eigen::Vector3d& point_cam) {
  const double inv_z = 1.0 / point_cam.z();
  const double u = camera.fx * point_cam.x() * inv_z + camera.cx;
  const double v = camera.fy * point_cam.y() * inv_z + camera.cy;
  Eigen::Vector3d e(obs.uv.x() - u, obs.uv.y() - v, 0.0);
  if (obs.IsStereo()) {
    e.z() = obs.u_right - (u - camera.FocalBaseline() * inv_z);
  }
  return e;
}

double ObservationChi2(const StereoCamera& camera, const Observation& obs,
                       const Eigen::Vector3d& point_cam) {
  return obs.inv_sigma2 *
         ReprojectionError(camera, obs, point_cam).squaredNorm();
}

bool IsOutlierObservation(const StereoCamera& camera, const Observation& obs,
                          const Eigen::Vector3d& point_cam, double chi2_mono,
                          double chi2_stereo) {
  if (!(point_cam.z() > 0)) return true;
  const double chi2 = ObservationChi2(camera, obs, point_cam);
  // A non-finite chi2 (e.g. overflow) also counts as an outlier.
  return !(chi2 <= (obs.IsStereo() ? chi2_stereo : chi2_mono));
}

}  // namespace dcslam
