// The documentation camera's pose predicted from the localization
// trajectory (paper eqs. 1-3): world_from_cam2(t) = world_from_cam0(t +
// offset) * cam0_from_cam2, with the documentation clock mapped into
// localization time by the offset prior. Used as the tracking motion prior
// and for metric scale at initialization.
#pragma once

#include <cstdint>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/geometry/trajectory.h"

namespace dcslam {

class TrajectoryPrior {
 public:
  // `time_offset_ns`: added to documentation timestamps gives localization
  // time (sensor.yaml time_offset_prior_s).
  TrajectoryPrior(const Trajectory* localization, const Rigid3d& cam0_from_cam2,
                  int64_t time_offset_ns);

  int64_t LocalizationTime(int64_t doc_timestamp_ns) const {
    return doc_timestamp_ns + time_offset_ns_;
  }
  // False when the localization trajectory has no pose then (outside it or
  // in a lost span).
  bool WorldFromDoc(int64_t doc_timestamp_ns, Rigid3d* world_from_cam2) const;
  bool DocFromWorld(int64_t doc_timestamp_ns, Rigid3d* cam2_from_world) const;
  // Distance the documentation camera centre travels between two of its
  // timestamps, integrated along the trajectory (for fragment scale). False
  // if the span is not fully covered.
  bool TravelledDistance(int64_t doc_t0_ns, int64_t doc_t1_ns,
                         double* distance_m) const;

  const Rigid3d& cam0_from_cam2() const { return cam0_from_cam2_; }

 private:
  const Trajectory* localization_;
  Rigid3d cam0_from_cam2_;
  int64_t time_offset_ns_;
};

}  // namespace dcslam
