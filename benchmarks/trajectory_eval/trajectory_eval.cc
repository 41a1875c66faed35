#include "benchmarks/trajectory_eval/trajectory_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "colmap_ext/geometry/geometry_json.h"
#include "colmap_ext/util/check.h"
#include "importers/dataset/dataset_files.h"

namespace dcslam {
namespace {

const char* AlignmentModelName(AlignmentModel model) {
  switch (model) {
    case AlignmentModel::kSim3:
      return "sim3";
    case AlignmentModel::kRigid3:
      return "se3";
    case AlignmentModel::kRotation:
      return "rotation";
  }
  return "unknown";
}

std::vector<TimedPose> SortedByTime(const std::vector<TimedPose>& poses) {
  std::vector<TimedPose> sorted = poses;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const TimedPose& a, const TimedPose& b) {
                     return a.timestamp_ns < b.timestamp_ns;
                   });
  return sorted;
}

struct Association {
  size_t estimate_index;
  size_t reference_index;
  int64_t abs_dt_ns;
};

// Both inputs sorted by time. The nearest reference of a time-ordered
// estimate sequence is non-decreasing, so a reference claimed twice can only
// be the previous one: keep the closer estimate to stay one-to-one.
std::vector<Association> Associate(const std::vector<TimedPose>& estimate,
                                   const std::vector<TimedPose>& reference,
                                   const TrajectoryEvalOptions& options) {
  std::vector<Association> matches;
  if (reference.empty()) return matches;
  for (size_t i = 0; i < estimate.size(); ++i) {
    const int64_t t = estimate[i].timestamp_ns + options.time_offset_ns;
    const auto it = std::lower_bound(reference.begin(), reference.end(), t,
                                     [](const TimedPose& p, int64_t value) {
                                       return p.timestamp_ns < value;
                                     });
    size_t best = static_cast<size_t>(it - reference.begin());
    if (best == reference.size() ||
        (best > 0 && t - reference[best - 1].timestamp_ns <=
                         reference[best].timestamp_ns - t)) {
      best = best == 0 ? 0 : best - 1;
    }
    const int64_t abs_dt = std::llabs(reference[best].timestamp_ns - t);
    if (abs_dt > options.max_time_difference_ns) continue;
    if (!matches.empty() && matches.back().reference_index == best) {
      if (abs_dt < matches.back().abs_dt_ns) matches.back() = {i, best, abs_dt};
      continue;
    }
    matches.push_back({i, best, abs_dt});
  }
  return matches;
}

Json StatsToJson(const ErrorStats& s) {
  Json j = Json::Object();
  j["count"] = static_cast<uint64_t>(s.count);
  j["rmse"] = s.rmse;
  j["mean"] = s.mean;
  j["median"] = s.median;
  j["std"] = s.std;
  j["min"] = s.min;
  j["max"] = s.max;
  return j;
}

}  // namespace

void TrajectoryEvalOptions::Check() const {
  DCSLAM_CHECK(max_time_difference_ns >= 0,
               "TrajectoryEvalOptions: max_time_difference_ns must be >= 0, "
               "got "
                   << max_time_difference_ns);
  DCSLAM_CHECK(
      std::isfinite(rpe_delta_m) && rpe_delta_m > 0.0,
      "TrajectoryEvalOptions: rpe_delta_m must be > 0, got " << rpe_delta_m);
}

ErrorStats ComputeErrorStats(const std::vector<double>& errors) {
  ErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  const double n = static_cast<double>(errors.size());
  double sum = 0.0, sum_sq = 0.0;
  for (const double e : errors) {
    sum += e;
    sum_sq += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;
  for (const double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);  // Population std, as numpy's default.
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  const size_t mid = sorted.size() / 2;
  s.median = sorted.size() % 2 == 1 ? sorted[mid]
                                    : 0.5 * (sorted[mid - 1] + sorted[mid]);
  return s;
}

double TrajectoryEvalResult::ate_rmse_percent_of_path() const {
  if (!(path_length_m > 0.0)) return 0.0;
  return 100.0 * ate_translation_m.rmse / path_length_m;
}

Json TrajectoryEvalResult::ToJson() const {
  Json j = Json::Object();
  j["num_estimate"] = static_cast<uint64_t>(num_estimate);
  j["num_reference"] = static_cast<uint64_t>(num_reference);
  j["num_associated"] = static_cast<uint64_t>(num_associated);
  Json align = Json::Object();
  align["scale"] = reference_from_estimate.scale;
  align["rotation_wxyz"] = QuaternionWxyzJson(reference_from_estimate.rotation);
  align["translation"] = Vector3Json(reference_from_estimate.translation);
  j["reference_from_estimate"] = align;
  j["path_length_m"] = path_length_m;
  j["ate_translation_m"] = StatsToJson(ate_translation_m);
  j["ate_rmse_percent_of_path"] = ate_rmse_percent_of_path();
  j["rpe_translation_m"] = StatsToJson(rpe_translation_m);
  j["rpe_rotation_deg"] = StatsToJson(rpe_rotation_deg);
  return j;
}

TrajectoryEvalResult EvaluateTrajectory(const std::vector<TimedPose>& estimate,
                                        const std::vector<TimedPose>& reference,
                                        const TrajectoryEvalOptions& options) {
  options.Check();
  TrajectoryEvalResult result;
  result.num_estimate = estimate.size();
  result.num_reference = reference.size();

  const std::vector<TimedPose> est_sorted = SortedByTime(estimate);
  const std::vector<TimedPose> ref_sorted = SortedByTime(reference);
  const std::vector<Association> matches =
      Associate(est_sorted, ref_sorted, options);
  result.num_associated = matches.size();
  DCSLAM_CHECK(matches.size() >= 3,
               "EvaluateTrajectory: only "
                   << matches.size() << " of " << estimate.size()
                   << " estimate poses associate with the " << reference.size()
                   << " reference poses within "
                   << options.max_time_difference_ns << " ns (time offset "
                   << options.time_offset_ns << " ns); need at least 3");

  std::vector<Rigid3d> est, ref;
  est.reserve(matches.size());
  ref.reserve(matches.size());
  for (const Association& m : matches) {
    est.push_back(est_sorted[m.estimate_index].world_from_cam);
    ref.push_back(ref_sorted[m.reference_index].world_from_cam);
  }

  if (options.align) {
    std::vector<Eigen::Vector3d> src, dst;
    for (size_t k = 0; k < est.size(); ++k) {
      src.push_back(est[k].translation);
      dst.push_back(ref[k].translation);
    }
    DCSLAM_CHECK(EstimateAlignment(options.alignment, src, dst, {},
                                   &result.reference_from_estimate),
                 "EvaluateTrajectory: "
                     << AlignmentModelName(options.alignment)
                     << " alignment of " << src.size()
                     << " associated positions is degenerate (collinear or "
                        "coincident); evaluate with align = false");
  }
  // Positions take the full similarity; orientations only its rotation, as
  // evo's PoseTrajectory3D.scale() + transform().
  const Sim3d& s = result.reference_from_estimate;
  for (Rigid3d& pose : est) {
    pose.rotation = (s.rotation * pose.rotation).normalized();
    pose.translation = s * pose.translation;
  }

  std::vector<double> ate;
  ate.reserve(est.size());
  for (size_t k = 0; k < est.size(); ++k) {
    ate.push_back((ref[k].translation - est[k].translation).norm());
    if (k > 0) {
      result.path_length_m +=
          (ref[k].translation - ref[k - 1].translation).norm();
    }
  }
  result.ate_translation_m = ComputeErrorStats(ate);

  // evo filter_pairs_by_path(all_pairs=False): an id wherever the path
  // accumulated since the last id reaches delta; consecutive ids pair up.
  std::vector<size_t> ids;
  double accumulated = 0.0;
  for (size_t k = 1; k < ref.size(); ++k) {
    accumulated += (ref[k].translation - ref[k - 1].translation).norm();
    if (accumulated >= options.rpe_delta_m) {
      ids.push_back(k);
      accumulated = 0.0;
    }
  }
  std::vector<double> rpe_t, rpe_r;
  for (size_t p = 1; p < ids.size(); ++p) {
    const size_t i = ids[p - 1], j = ids[p];
    const Rigid3d ref_rel = ref[i].Inverse() * ref[j];
    const Rigid3d est_rel = est[i].Inverse() * est[j];
    const Rigid3d error = ref_rel.Inverse() * est_rel;
    rpe_t.push_back(error.translation.norm());
    rpe_r.push_back(RotationAngleDeg(error.rotation));
  }
  result.rpe_translation_m = ComputeErrorStats(rpe_t);
  result.rpe_rotation_deg = ComputeErrorStats(rpe_r);
  return result;
}

TrajectoryEvalResult EvaluateTumTrajectories(
    const std::string& estimate_path, const std::string& reference_path,
    const TrajectoryEvalOptions& options) {
  return EvaluateTrajectory(ReadTumTrajectory(estimate_path),
                            ReadTumTrajectory(reference_path), options);
}

}  // namespace dcslam
