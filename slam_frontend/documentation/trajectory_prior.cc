#include "slam_frontend/documentation/trajectory_prior.h"

#include <algorithm>

#include "colmap_ext/util/check.h"

namespace dcslam {

TrajectoryPrior::TrajectoryPrior(const Trajectory* localization,
                                 const Rigid3d& cam0_from_cam2,
                                 int64_t time_offset_ns)
    : localization_(localization),
      cam0_from_cam2_(cam0_from_cam2),
      time_offset_ns_(time_offset_ns) {
  DCSLAM_CHECK(localization_ != nullptr, "TrajectoryPrior needs a trajectory");
}

bool TrajectoryPrior::WorldFromDoc(int64_t doc_timestamp_ns,
                                   Rigid3d* world_from_cam2) const {
  Rigid3d world_from_cam0;
  if (!localization_->Interpolate(LocalizationTime(doc_timestamp_ns),
                                  &world_from_cam0)) {
    return false;
  }
  *world_from_cam2 = world_from_cam0 * cam0_from_cam2_;
  return true;
}

bool TrajectoryPrior::DocFromWorld(int64_t doc_timestamp_ns,
                                   Rigid3d* cam2_from_world) const {
  Rigid3d world_from_cam2;
  if (!WorldFromDoc(doc_timestamp_ns, &world_from_cam2)) return false;
  *cam2_from_world = world_from_cam2.Inverse();
  return true;
}

bool TrajectoryPrior::TravelledDistance(int64_t doc_t0_ns, int64_t doc_t1_ns,
                                        double* distance_m) const {
  if (doc_t1_ns < doc_t0_ns) std::swap(doc_t0_ns, doc_t1_ns);
  const int64_t t0 = LocalizationTime(doc_t0_ns);
  const int64_t t1 = LocalizationTime(doc_t1_ns);
  // Sample at the trajectory's knots inside the span, plus both ends.
  std::vector<int64_t> times{t0};
  for (const TimedPose& knot : localization_->knots()) {
    if (knot.timestamp_ns > t0 && knot.timestamp_ns < t1) {
      times.push_back(knot.timestamp_ns);
    }
  }
  times.push_back(t1);
  double total = 0.0;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < times.size(); ++i) {
    Rigid3d world_from_cam0;
    if (!localization_->Interpolate(times[i], &world_from_cam0)) return false;
    const Eigen::Vector3d center =
        (world_from_cam0 * cam0_from_cam2_).translation;
    if (i > 0) total += (center - previous).norm();
    previous = center;
  }
  *distance_m = total;
  return true;
}

}  // namespace dcslam
