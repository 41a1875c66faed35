// Absolute and relative trajectory error (ATE/RPE) with the conventions of
// the evo tool (evo_ape / evo_rpe), so numbers are comparable with published
// results: nearest-timestamp association, Umeyama alignment of positions,
// population statistics, and RPE pairs chained by travelled distance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/geometry/sim3.h"
#include "colmap_ext/geometry/trajectory.h"
#include "colmap_ext/util/json.h"

namespace dcslam {

struct TrajectoryEvalOptions {
  // Association tolerance (evo: --t_max_diff 0.01 s).
  int64_t max_time_difference_ns = 10000000;
  // Added to estimate timestamps before association (evo: --t_offset).
  int64_t time_offset_ns = 0;
  // SE3 for metric (stereo) estimates; kSim3 for monocular ones.
  AlignmentModel alignment = AlignmentModel::kRigid3;
  // false: compare the trajectories in the frames they are given in.
  bool align = true;
  // RPE pairs are separated by this travelled reference distance
  // (evo: --delta 1 --delta_unit m).
  double rpe_delta_m = 1.0;
  void Check() const;
};

// evo's statistics: std is the population standard deviation.
struct ErrorStats {
  size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;
  double min = 0.0;
  double max = 0.0;
};

// All zeros for an empty input.
ErrorStats ComputeErrorStats(const std::vector<double>& errors);

struct TrajectoryEvalResult {
  size_t num_estimate = 0;
  size_t num_reference = 0;
  size_t num_associated = 0;
  // Applied to the estimate before computing errors (identity if !align).
  Sim3d reference_from_estimate;
  // Path length of the associated reference poses.
  double path_length_m = 0.0;
  // APE, translation part, after alignment.
  ErrorStats ate_translation_m;
  // RPE over rpe_delta_m; empty stats if the path is shorter than 2 deltas.
  ErrorStats rpe_translation_m;
  ErrorStats rpe_rotation_deg;

  // 0 for a zero-length path.
  double ate_rmse_percent_of_path() const;
  Json ToJson() const;
};

// Associates each estimate pose (time order) with the nearest reference pose
// within the tolerance, one-to-one; aligns the estimate positions onto the
// reference (Umeyama); then computes APE and RPE, where
// E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j), Q reference and P aligned estimate.
// RPE pair indices follow evo (all_pairs=false): the ids where the
// accumulated reference path since the previous id reaches delta, paired
// consecutively. Throws dcslam::Error if fewer than 3 poses associate or the
// alignment is degenerate (e.g. a straight line; use align = false).
TrajectoryEvalResult EvaluateTrajectory(const std::vector<TimedPose>& estimate,
                                        const std::vector<TimedPose>& reference,
                                        const TrajectoryEvalOptions& options);

// Reads both TUM files and evaluates them.
TrajectoryEvalResult EvaluateTumTrajectories(
    const std::string& estimate_path, const std::string& reference_path,
    const TrajectoryEvalOptions& options);

}  // namespace dcslam
