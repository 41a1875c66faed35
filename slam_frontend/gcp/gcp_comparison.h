// Comparison of estimated tag positions with surveyed reference positions
// (RTK / total station): every inter-tag distance, a regression through the
// origin of estimated on reference distances (the paper's accuracy figure),
// relative errors, and a similarity (Helmert) fit with per-tag residuals,
// also leave-one-out (each tag as a check point of a fit to the others).
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <vector>

#include "colmap_ext/geometry/sim3.h"
#include "colmap_ext/util/json.h"
#include "importers/dataset/dataset_files.h"

namespace dcslam {

struct TagPairDistance {
  int tag_a = -1, tag_b = -1;
  double estimated = 0.0, reference = 0.0;
  double error = 0.0;           // estimated - reference.
  double relative_error = 0.0;  // error / reference.
  // sqrt(sigma_a^2 + sigma_b^2) of the reference survey.
  double reference_sigma = 0.0;
};

// y ~ slope * x through the origin (least squares).
struct OriginRegression {
  double slope = 0.0;
  // 1 - SS_res / sum (y - mean y)^2: how much of the distances' variation
  // the line explains. Regression software often reports the uncentred
  // form for fits through the origin, which is close to 1 for almost any
  // data; both are given.
  double r2 = 0.0;
  double r2_uncentered = 0.0;
  double residual_rms = 0.0;
};

struct HelmertResidual {
  int tag_id = -1;
  Eigen::Vector3d residual = Eigen::Vector3d::Zero();  // reference - fit.
  // The same with this tag left out of the fit (needs >= 4 tags).
  std::optional<Eigen::Vector3d> leave_one_out;
};

struct HelmertFit {
  Sim3d reference_from_model;
  std::vector<HelmertResidual> residuals;
  double rms = 0.0;  // Of |residual|.
  double max = 0.0;
  std::optional<double> leave_one_out_rms;
};

struct GcpComparison {
  std::vector<int> matched;            // In both, sorted.
  std::vector<int> unreferenced;       // Estimated, not in the reference.
  std::vector<int> unseen;             // In the reference, not estimated.
  std::vector<TagPairDistance> pairs;  // Sorted by (tag_a, tag_b).
  // Set with >= 2 matched tags.
  std::optional<OriginRegression> regression;
  double mean_abs_relative_error = 0.0;
  double max_abs_relative_error = 0.0;
  double mean_relative_error = 0.0;  // Signed: a scale bias.
  double rms_error = 0.0;            // Of the distance errors (metres).
  double mean_abs_error = 0.0;
  // Mean of the pairs' reference_sigma: the error the reference's own
  // uncertainty alone would cause is about 0.8 times this.
  double mean_reference_sigma = 0.0;
  double max_abs_error = 0.0;
  // Set with >= 3 non-collinear matched tags.
  std::optional<HelmertFit> helmert;

  Json ToJson() const;
};

OriginRegression FitThroughOrigin(const std::vector<double>& x,
                                  const std::vector<double>& y);

// reference ~ S * estimated (Umeyama); nullopt for < 3 or collinear tags.
std::optional<HelmertFit> FitHelmert(
    const std::map<int, Eigen::Vector3d>& estimated,
    const std::map<int, Eigen::Vector3d>& reference);

GcpComparison CompareWithReference(
    const std::map<int, Eigen::Vector3d>& estimated,
    const std::vector<GroundControlPoint>& reference);

}  // namespace dcslam
