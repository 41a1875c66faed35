#include "slam_frontend/gcp/gcp_comparison.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/geometry/geometry_json.h"
#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

std::optional<Sim3d> Umeyama(const std::map<int, Eigen::Vector3d>& estimated,
                             const std::map<int, Eigen::Vector3d>& reference,
                             int skip_id) {
  std::vector<Eigen::Vector3d> src, dst;
  for (const auto& [id, xyz] : estimated) {
    DCSLAM_CHECK(reference.count(id),
                 "tag " << id << " has no reference position");
    if (id == skip_id) continue;
    src.push_back(xyz);
    dst.push_back(reference.at(id));
  }
  Sim3d reference_from_model;
  if (!EstimateAlignment(AlignmentModel::kSim3, src, dst, {},
                         &reference_from_model)) {
    return std::nullopt;
  }
  return reference_from_model;
}

Json HelmertJson(const HelmertFit& fit) {
  Json j = Json::Object();
  const Sim3d& s = fit.reference_from_model;
  j["scale"] = s.scale;
  j["rotation_wxyz"] = QuaternionWxyzJson(s.rotation);
  j["translation"] = Vector3Json(s.translation);
  j["rms_m"] = fit.rms;
  j["max_m"] = fit.max;
  if (fit.leave_one_out_rms) j["leave_one_out_rms_m"] = *fit.leave_one_out_rms;
  Json residuals = Json::Array();
  for (const HelmertResidual& r : fit.residuals) {
    Json e = Json::Object();
    e["tag_id"] = r.tag_id;
    e["residual_m"] = Vector3Json(r.residual);
    if (r.leave_one_out) e["leave_one_out_m"] = Vector3Json(*r.leave_one_out);
    residuals.push_back(e);
  }
  j["residuals"] = residuals;
  return j;
}

}  // namespace

OriginRegression FitThroughOrigin(const std::vector<double>& x,
                                  const std::vector<double>& y) {
  DCSLAM_CHECK(x.size() == y.size() && !x.empty(),
               "a regression needs matching, non-empty samples");
  double sxx = 0.0, sxy = 0.0, syy = 0.0, mean_y = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    sxx += x[k] * x[k];
    sxy += x[k] * y[k];
    syy += y[k] * y[k];
    mean_y += y[k] / x.size();
  }
  DCSLAM_CHECK(sxx > 0.0, "a regression needs a non-zero x");
  OriginRegression fit;
  fit.slope = sxy / sxx;
  double ss_res = 0.0, ss_tot = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    const double r = y[k] - fit.slope * x[k];
    ss_res += r * r;
    ss_tot += (y[k] - mean_y) * (y[k] - mean_y);
  }
  // One sample, or all equal: the centred form is undefined; report the
  // fit as perfect only if it is.
  fit.r2 = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : (ss_res == 0.0 ? 1.0 : 0.0);
  fit.r2_uncentered = syy > 0.0 ? 1.0 - ss_res / syy : 1.0;
  fit.residual_rms = std::sqrt(ss_res / x.size());
  return fit;
}

std::optional<HelmertFit> FitHelmert(
    const std::map<int, Eigen::Vector3d>& estimated,
    const std::map<int, Eigen::Vector3d>& reference) {
  const std::optional<Sim3d> s = Umeyama(estimated, reference, -1);
  if (!s) return std::nullopt;
  HelmertFit fit;
  fit.reference_from_model = *s;
  double sum_sq = 0.0, loo_sum_sq = 0.0;
  int loo_count = 0;
  for (const auto& [id, xyz] : estimated) {
    HelmertResidual r;
    r.tag_id = id;
    r.residual = reference.at(id) - *s * xyz;
    sum_sq += r.residual.squaredNorm();
    fit.max = std::max(fit.max, r.residual.norm());
    if (estimated.size() >= 4) {
      if (const auto loo = Umeyama(estimated, reference, id)) {
        r.leave_one_out = reference.at(id) - *loo * xyz;
        loo_sum_sq += r.leave_one_out->squaredNorm();
        ++loo_count;
      }
    }
    fit.residuals.push_back(r);
  }
  fit.rms = std::sqrt(sum_sq / estimated.size());
  if (loo_count > 0) fit.leave_one_out_rms = std::sqrt(loo_sum_sq / loo_count);
  return fit;
}

GcpComparison CompareWithReference(
    const std::map<int, Eigen::Vector3d>& estimated,
    const std::vector<GroundControlPoint>& reference) {
  GcpComparison c;
  std::map<int, const GroundControlPoint*> ref;
  for (const GroundControlPoint& g : reference) ref[g.tag_id] = &g;
  std::map<int, Eigen::Vector3d> est_matched, ref_matched;
  for (const auto& [id, xyz] : estimated) {
    if (ref.count(id)) {
      c.matched.push_back(id);
      est_matched[id] = xyz;
      ref_matched[id] = ref.at(id)->xyz;
    } else {
      c.unreferenced.push_back(id);
    }
  }
  for (const auto& [id, g] : ref) {
    if (!estimated.count(id)) c.unseen.push_back(id);
  }
  std::vector<double> x, y;
  for (size_t a = 0; a < c.matched.size(); ++a) {
    for (size_t b = a + 1; b < c.matched.size(); ++b) {
      const int ia = c.matched[a], ib = c.matched[b];
      TagPairDistance p;
      p.tag_a = ia;
      p.tag_b = ib;
      p.estimated = (est_matched[ia] - est_matched[ib]).norm();
      p.reference = (ref_matched[ia] - ref_matched[ib]).norm();
      if (p.reference <= 0.0) continue;  // Coincident reference points.
      p.error = p.estimated - p.reference;
      p.relative_error = p.error / p.reference;
      p.reference_sigma = std::hypot(ref.at(ia)->sigma, ref.at(ib)->sigma);
      c.pairs.push_back(p);
      x.push_back(p.reference);
      y.push_back(p.estimated);
    }
  }
  if (!c.pairs.empty()) {
    c.regression = FitThroughOrigin(x, y);
    double sum_sq = 0.0;
    for (const TagPairDistance& p : c.pairs) {
      const double rel = std::abs(p.relative_error);
      c.mean_abs_relative_error += rel / c.pairs.size();
      c.mean_relative_error += p.relative_error / c.pairs.size();
      c.max_abs_relative_error = std::max(c.max_abs_relative_error, rel);
      c.max_abs_error = std::max(c.max_abs_error, std::abs(p.error));
      c.mean_abs_error += std::abs(p.error) / c.pairs.size();
      c.mean_reference_sigma += p.reference_sigma / c.pairs.size();
      sum_sq += p.error * p.error;
    }
    c.rms_error = std::sqrt(sum_sq / c.pairs.size());
  }
  c.helmert = FitHelmert(est_matched, ref_matched);
  return c;
}

Json GcpComparison::ToJson() const {
  Json j = Json::Object();
  j["num_tags_matched"] = static_cast<int64_t>(matched.size());
  j["tags_matched"] = Json::ArrayOf(matched);
  j["tags_unreferenced"] = Json::ArrayOf(unreferenced);
  j["tags_unseen"] = Json::ArrayOf(unseen);
  j["num_pairs"] = static_cast<int64_t>(pairs.size());
  // Every key is present; null when there are too few tags.
  const bool fit = regression.has_value();
  auto value = [fit](double v) { return fit ? Json(v) : Json(); };
  j["mean_abs_relative_error"] = value(mean_abs_relative_error);
  j["max_abs_relative_error"] = value(max_abs_relative_error);
  j["mean_relative_error"] = value(mean_relative_error);
  j["rms_distance_error_m"] = value(rms_error);
  j["max_abs_distance_error_m"] = value(max_abs_error);
  j["mean_abs_distance_error_m"] = value(mean_abs_error);
  j["mean_reference_sigma_m"] = value(mean_reference_sigma);
  j["slope"] = fit ? Json(regression->slope) : Json();
  j["r2"] = fit ? Json(regression->r2) : Json();
  j["r2_uncentered"] = fit ? Json(regression->r2_uncentered) : Json();
  j["regression_residual_rms_m"] =
      fit ? Json(regression->residual_rms) : Json();
  j["helmert"] = helmert ? HelmertJson(*helmert) : Json();
  return j;
}

}  // namespace dcslam
