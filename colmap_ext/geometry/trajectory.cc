#include "colmap_ext/geometry/trajectory.h"

#include <algorithm>

#include "colmap_ext/util/check.h"

namespace dcslam {

void Trajectory::Add(int64_t timestamp_ns, const Rigid3d& world_from_cam,
                     bool break_before) {
  DCSLAM_CHECK(knots_.empty() || timestamp_ns > knots_.back().timestamp_ns,
               "trajectory timestamps must strictly increase ("
                   << timestamp_ns << " ns after " << knots_.back().timestamp_ns
                   << " ns)");
  TimedPose knot{timestamp_ns, world_from_cam};
  knot.world_from_cam.rotation.normalize();
  knots_.push_back(knot);
  knot_s_.push_back(ToRelativeSeconds(timestamp_ns));
  break_before_.push_back(break_before ? 1 : 0);
  if (knots_.size() >= 2) {
    segments_.emplace_back();
    ComputeSegment(knots_.size() - 2);
  }
}

void Trajectory::UpdatePose(size_t index, const Rigid3d& world_from_cam) {
  DCSLAM_CHECK(index < knots_.size(),
               "trajectory index " << index << " out of range");
  knots_[index].world_from_cam = world_from_cam;
  knots_[index].world_from_cam.rotation.normalize();
  if (index > 0) ComputeSegment(index - 1);
  if (index + 1 < knots_.size()) ComputeSegment(index);
}

void Trajectory::ComputeSegment(size_t k) {
  const TimedPose& a = knots_[k];
  const TimedPose& b = knots_[k + 1];
  Segment& seg = segments_[k];
  const int64_t dt_ns = b.timestamp_ns - a.timestamp_ns;
  seg.valid =
      !break_before_[k + 1] && (max_gap_ns_ <= 0 || dt_ns <= max_gap_ns_);
  seg.t0_s = knot_s_[k];
  seg.dt_s = knot_s_[k + 1] - knot_s_[k];
  seg.q0 = a.world_from_cam.rotation;
  seg.omega = LogSO3<double>(a.world_from_cam.rotation.conjugate() *
                             b.world_from_cam.rotation);
  seg.p0 = a.world_from_cam.translation;
  seg.dp = b.world_from_cam.translation - a.world_from_cam.translation;
}

int64_t Trajectory::reference_ns() const {
  return knots_.empty() ? 0 : knots_.front().timestamp_ns;
}
int64_t Trajectory::start_ns() const {
  DCSLAM_CHECK(!knots_.empty(), "empty trajectory");
  return knots_.front().timestamp_ns;
}
int64_t Trajectory::end_ns() const {
  DCSLAM_CHECK(!knots_.empty(), "empty trajectory");
  return knots_.back().timestamp_ns;
}

double Trajectory::ToRelativeSeconds(int64_t t_ns) const {
  const int64_t ref = knots_.empty() ? t_ns : knots_.front().timestamp_ns;
  return static_cast<double>(t_ns - ref) * 1e-9;
}

int64_t Trajectory::FromRelativeSeconds(double t_s) const {
  return reference_ns() + static_cast<int64_t>(std::llround(t_s * 1e9));
}

int Trajectory::FindSegment(double t_rel_s) const {
  if (knots_.size() < 2 || !(t_rel_s >= knot_s_.front()) ||
      !(t_rel_s <= knot_s_.back())) {
    return -1;
  }
  // First knot strictly after t, so t in [k, k+1); the last knot maps to the
  // final segment.
  auto it = std::upper_bound(knot_s_.begin(), knot_s_.end(), t_rel_s);
  int k = static_cast<int>(it - knot_s_.begin()) - 1;
  k = std::min(k, static_cast<int>(segments_.size()) - 1);
  return segments_[k].valid ? k : -1;
}

int Trajectory::FindSegmentNs(int64_t t_ns) const {
  if (knots_.size() < 2 || t_ns < knots_.front().timestamp_ns ||
      t_ns > knots_.back().timestamp_ns) {
    return -1;
  }
  auto it = std::upper_bound(
      knots_.begin(), knots_.end(), t_ns,
      [](int64_t t, const TimedPose& p) { return t < p.timestamp_ns; });
  int k = static_cast<int>(it - knots_.begin()) - 1;
  k = std::min(k, static_cast<int>(segments_.size()) - 1);
  return segments_[k].valid ? k : -1;
}

bool Trajectory::Interpolate(int64_t t_ns, Rigid3d* world_from_cam) const {
  if (knots_.size() == 1 && t_ns == knots_.front().timestamp_ns) {
    *world_from_cam = knots_.front().world_from_cam;
    return true;
  }
  const int k = FindSegmentNs(t_ns);
  if (k < 0) return false;
  // Exact knots are returned as stored, not recomputed through SLERP.
  if (t_ns == knots_[k].timestamp_ns) {
    *world_from_cam = knots_[k].world_from_cam;
    return true;
  }
  if (t_ns == knots_[k + 1].timestamp_ns) {
    *world_from_cam = knots_[k + 1].world_from_cam;
    return true;
  }
  const Segment& seg = segments_[k];
  const double alpha =
      static_cast<double>(t_ns - knots_[k].timestamp_ns) /
      static_cast<double>(knots_[k + 1].timestamp_ns - knots_[k].timestamp_ns);
  world_from_cam->rotation = seg.q0 * ExpSO3<double>(seg.omega * alpha);
  world_from_cam->translation = seg.p0 + seg.dp * alpha;
  return true;
}

bool Trajectory::InterpolateWithDerivative(
    double t_rel_s, Rigid3d* world_from_cam, Eigen::Vector3d* velocity_world,
    Eigen::Vector3d* angular_velocity_cam) const {
  if (!InterpolateAt(t_rel_s, world_from_cam)) return false;
  const Segment& seg = segments_[FindSegment(t_rel_s)];
  // R(t) = R0 Exp(alpha w): the body-frame rate is w / dt (w commutes with
  // Exp(alpha w)).
  if (velocity_world) *velocity_world = seg.dp / seg.dt_s;
  if (angular_velocity_cam) *angular_velocity_cam = seg.omega / seg.dt_s;
  return true;
}

}  // namespace dcslam
