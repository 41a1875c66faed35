// TrajectoryCorrection: control poses on the chains of valid trajectory
// segments, and the corrected trajectory (see dual_bundle_adjuster.h).
#include <algorithm>
#include <cmath>

#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/dual_bundle_adjuster.h"

namespace dcslam {

TrajectoryCorrection::TrajectoryCorrection(const Trajectory* trajectory,
                                           double control_interval_s)
    : trajectory_(trajectory) {
  DCSLAM_CHECK(trajectory != nullptr && trajectory->size() >= 2,
               "TrajectoryCorrection: need a trajectory with >= 2 knots");
  DCSLAM_CHECK(std::isfinite(control_interval_s) && control_interval_s > 0,
               "TrajectoryCorrection: control interval must be positive, got "
                   << control_interval_s << " s");
  const std::vector<TimedPose>& knots = trajectory->knots();
  for (const TrajectorySpan& span : ValidTrajectorySpans(*trajectory)) {
    Chain chain;
    chain.span = span;
    chain.first_control = control_s_.size();
    const int64_t t0 = knots[span.first_knot].timestamp_ns;
    const int64_t duration_ns = knots[span.last_knot].timestamp_ns - t0;
    // Uniform spacing closest to the requested interval, ends included.
    const int64_t n = std::max<int64_t>(
        1, std::llround(duration_ns * 1e-9 / control_interval_s));
    for (int64_t j = 0; j <= n; ++j) {
      const int64_t t_ns =
          t0 + std::llround(static_cast<double>(duration_ns) * j / n);
      control_ns_.push_back(t_ns);
      control_s_.push_back(trajectory->ToRelativeSeconds(t_ns));
      chain_of_.push_back(chains_.size());
      original_.push_back(OriginalAt(t_ns, chain));
    }
    chain.num_controls = static_cast<size_t>(n + 1);
    chains_.push_back(chain);
  }
  controls_ = original_;
}

Rigid3d TrajectoryCorrection::OriginalAt(int64_t t_ns,
                                         const Chain& chain) const {
  // A chain's last knot before a break is not interpolable (its segment
  // is the invalid one), so it is taken as stored.
  const TimedPose& last = trajectory_->knots()[chain.span.last_knot];
  if (t_ns == last.timestamp_ns) return last.world_from_cam;
  Rigid3d pose;
  DCSLAM_CHECK(trajectory_->Interpolate(t_ns, &pose),
               "TrajectoryCorrection: no pose at control time " << t_ns);
  return pose;
}

int TrajectoryCorrection::FindInterval(double t_rel_s) const {
  auto it = std::upper_bound(control_s_.begin(), control_s_.end(), t_rel_s);
  int k = static_cast<int>(it - control_s_.begin()) - 1;
  if (k < 0) return -1;
  const auto same_chain = [&](int a, int b) {
    return b < static_cast<int>(control_s_.size()) &&
           chain_of_[a] == chain_of_[b];
  };
  if (same_chain(k, k + 1)) return k;
  // Exactly at a chain's last control: its last interval.
  if (t_rel_s == control_s_[k] && k > 0 && same_chain(k - 1, k)) return k - 1;
  return -1;
}

TrajectoryControlInterval TrajectoryCorrection::Interval(size_t k) const {
  TrajectoryControlInterval interval;
  interval.t0_s = control_s_[k];
  interval.t1_s = control_s_[k + 1];
  interval.world_from_cam0_t0 = original_[k];
  interval.world_from_cam0_t1 = original_[k + 1];
  return interval;
}

double TrajectoryCorrection::IntervalPathLength(size_t k) const {
  const std::vector<TimedPose>& knots = trajectory_->knots();
  auto it = std::upper_bound(
      knots.begin(), knots.end(), control_ns_[k],
      [](int64_t t, const TimedPose& p) { return t < p.timestamp_ns; });
  double length = 0.0;
  Eigen::Vector3d previous = original_[k].translation;
  for (; it != knots.end() && it->timestamp_ns < control_ns_[k + 1]; ++it) {
    length += (it->world_from_cam.translation - previous).norm();
    previous = it->world_from_cam.translation;
  }
  return length + (original_[k + 1].translation - previous).norm();
}

bool TrajectoryCorrection::WorldFromCam0(double t_rel_s,
                                         Rigid3d* world_from_cam0) const {
  const int k = FindInterval(t_rel_s);
  if (k < 0) return false;
  Rigid3d original;
  if (!trajectory_->InterpolateAt(t_rel_s, &original)) {
    if (t_rel_s != control_s_[k + 1]) return false;
    original = original_[k + 1];
  }
  *world_from_cam0 = CorrectedWorldFromCam0(
      Interval(k), controls_[k], controls_[k + 1], t_rel_s, original);
  return true;
}

Trajectory TrajectoryCorrection::Apply() const {
  const std::vector<TimedPose>& knots = trajectory_->knots();
  std::vector<char> after_valid_segment(knots.size(), 0);
  for (const Chain& chain : chains_) {
    for (size_t j = chain.span.first_knot + 1; j <= chain.span.last_knot; ++j) {
      after_valid_segment[j] = 1;
    }
  }
  Trajectory corrected(trajectory_->max_gap_ns());
  for (size_t j = 0; j < knots.size(); ++j) {
    Rigid3d pose = knots[j].world_from_cam;
    const double t = trajectory_->ToRelativeSeconds(knots[j].timestamp_ns);
    const int k = FindInterval(t);
    if (k >= 0) {
      pose = CorrectedWorldFromCam0(Interval(k), controls_[k], controls_[k + 1],
                                    t, pose);
    }
    // An invalid segment (break or gap) stays invalid in the copy.
    corrected.Add(knots[j].timestamp_ns, pose,
                  j > 0 && !after_valid_segment[j]);
  }
  return corrected;
}

}  // namespace dcslam
