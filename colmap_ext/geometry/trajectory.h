// A timestamped sequence of world_from_cam poses with interpolation at any
// time. Between two knots the camera centre moves linearly and the rotation
// turns at constant rate about a fixed axis (SLERP). Interpolation is
// templated so a continuous time variable can be optimized by Ceres
// autodiff; d/dt is exact within each segment.
//
// Times: knots are int64 nanoseconds. The continuous-time API uses seconds
// relative to reference_ns() (the first knot) so doubles keep ns precision.
#pragma once

#include <cstdint>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"

namespace dcslam {

struct TimedPose {
  int64_t timestamp_ns = 0;
  Rigid3d world_from_cam;
};

class Trajectory {
 public:
  // Segments longer than max_gap_ns (0 = unlimited) are never interpolated:
  // a tracking-loss span stays a hole instead of a silent straight line.
  explicit Trajectory(int64_t max_gap_ns = 0) : max_gap_ns_(max_gap_ns) {}

  // Timestamps must strictly increase; throws dcslam::Error otherwise.
  // `break_before` marks a discontinuity (e.g. an unregistered sub-map):
  // no interpolation across it.
  void Add(int64_t timestamp_ns, const Rigid3d& world_from_cam,
           bool break_before = false);
  // Replaces a knot's pose (after optimization), updating its segments.
  void UpdatePose(size_t index, const Rigid3d& world_from_cam);

  size_t size() const { return knots_.size(); }
  bool empty() const { return knots_.empty(); }
  const std::vector<TimedPose>& knots() const { return knots_; }
  int64_t reference_ns() const;
  int64_t start_ns() const;
  int64_t end_ns() const;
  int64_t max_gap_ns() const { return max_gap_ns_; }

  double ToRelativeSeconds(int64_t t_ns) const;
  int64_t FromRelativeSeconds(double t_s) const;

  // Index k of the segment [k, k+1] that contains t, or -1 if t lies
  // outside the trajectory or in a gap.
  int FindSegment(double t_rel_s) const;
  int FindSegmentNs(int64_t t_ns) const;

  // Exact-time interpolation; false outside the trajectory or in a gap.
  bool Interpolate(int64_t t_ns, Rigid3d* world_from_cam) const;

  // Continuous time in relative seconds (double or ceres::Jet).
  template <typename T>
  bool InterpolateAt(const T& t_rel_s, Rigid3<T>* world_from_cam) const {
    const int k = FindSegment(ScalarValue(t_rel_s));
    if (k < 0) return false;
    const Segment& seg = segments_[k];
    const T alpha = (t_rel_s - T(seg.t0_s)) / T(seg.dt_s);
    const Vector3<T> omega = seg.omega.template cast<T>() * alpha;
    world_from_cam->rotation = seg.q0.template cast<T>() * ExpSO3<T>(omega);
    world_from_cam->translation =
        seg.p0.template cast<T>() + seg.dp.template cast<T>() * alpha;
    return true;
  }

  // Pose and its time derivative: d(centre)/dt in the world frame and the
  // body-frame angular velocity (rad/s), both constant within a segment.
  bool InterpolateWithDerivative(double t_rel_s, Rigid3d* world_from_cam,
                                 Eigen::Vector3d* velocity_world,
                                 Eigen::Vector3d* angular_velocity_cam) const;

 private:
  struct Segment {
    bool valid = false;
    double t0_s = 0.0;
    double dt_s = 1.0;
    Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // Log(R0^T R1)
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  };
  void ComputeSegment(size_t k);

  int64_t max_gap_ns_;
  std::vector<TimedPose> knots_;
  std::vector<double> knot_s_;      // Relative seconds per knot.
  std::vector<char> break_before_;  // Per knot.
  std::vector<Segment> segments_;   // segments_[k] spans knots k..k+1.
};

}  // namespace dcslam
