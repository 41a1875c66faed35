#include "slam_frontend/gcp/gcp_comparison.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

GroundControlPoint Gcp(int id, double x, double y, double z, double sigma) {
  GroundControlPoint g;
  g.tag_id = id;
  g.xyz = Eigen::Vector3d(x, y, z);
  g.sigma = sigma;
  return g;
}

TEST(FitThroughOrigin, HandComputed) {
  // slope = sum xy / sum x^2 = 14.5 / 14 = 29 / 28. Residuals 1.8/28,
  // -4.8/28, 2.6/28: SS_res = 33.04 / 784. SS_tot = 15.06 - 6.2^2 / 3,
  // sum y^2 = 15.06.
  const OriginRegression r = FitThroughOrigin({1, 2, 3}, {1.1, 1.9, 3.2});
  const double ss_res = 33.04 / 784.0;
  const double ss_tot = 15.06 - 6.2 * 6.2 / 3.0;
  EXPECT_NEAR(r.slope, 29.0 / 28.0, 1e-12);
  EXPECT_NEAR(r.r2, 1.0 - ss_res / ss_tot, 1e-12);
  EXPECT_NEAR(r.r2, 0.981242, 1e-6);
  EXPECT_NEAR(r.r2_uncentered, 1.0 - ss_res / 15.06, 1e-12);
  EXPECT_NEAR(r.residual_rms, std::sqrt(ss_res / 3.0), 1e-12);
  // A perfect line.
  const OriginRegression exact = FitThroughOrigin({1, 2}, {1.5, 3.0});
  EXPECT_DOUBLE_EQ(exact.slope, 1.5);
  EXPECT_DOUBLE_EQ(exact.r2, 1.0);
  EXPECT_THROW(FitThroughOrigin({}, {}), Error);
  EXPECT_THROW(FitThroughOrigin({0, 0}, {1, 2}), Error);
}

TEST(CompareWithReference, DistancesAndLists) {
  // Estimated 3-4-5 triangle; the reference stretches the 0-1 side by 1%.
  const std::map<int, Eigen::Vector3d> estimated = {
      {1, Eigen::Vector3d(0, 0, 0)},
      {2, Eigen::Vector3d(3, 0, 0)},
      {4, Eigen::Vector3d(0, 4, 0)},
      {8, Eigen::Vector3d(9, 9, 0)}};  // Not in the reference.
  const std::vector<GroundControlPoint> reference = {
      Gcp(1, 0, 0, 0, 0.003), Gcp(2, 3.03, 0, 0, 0.004), Gcp(4, 0, 4, 0, 0.0),
      Gcp(6, 1, 1, 1, 0.01)};  // 6 never seen.
  const GcpComparison c = CompareWithReference(estimated, reference);
  EXPECT_EQ(c.matched, (std::vector<int>{1, 2, 4}));
  EXPECT_EQ(c.unreferenced, std::vector<int>{8});
  EXPECT_EQ(c.unseen, std::vector<int>{6});
  ASSERT_EQ(c.pairs.size(), 3u);
  // Pair (1, 2): 3 against 3.03.
  EXPECT_EQ(c.pairs[0].tag_a, 1);
  EXPECT_EQ(c.pairs[0].tag_b, 2);
  EXPECT_NEAR(c.pairs[0].error, -0.03, 1e-12);
  EXPECT_NEAR(c.pairs[0].relative_error, -0.03 / 3.03, 1e-12);
  EXPECT_NEAR(c.pairs[0].reference_sigma, 0.005, 1e-12);
  // Pair (1, 4): exact. Pair (2, 4): 5 against hypot(3.03, 4).
  EXPECT_NEAR(c.pairs[1].error, 0.0, 1e-12);
  const double d24 = std::hypot(3.03, 4.0);
  EXPECT_NEAR(c.pairs[2].relative_error, (5.0 - d24) / d24, 1e-12);
  const double rel01 = 0.03 / 3.03, rel24 = (d24 - 5.0) / d24;
  EXPECT_NEAR(c.mean_abs_relative_error, (rel01 + rel24) / 3.0, 1e-12);
  EXPECT_NEAR(c.max_abs_relative_error, rel01, 1e-12);
  EXPECT_NEAR(c.mean_relative_error, -(rel01 + rel24) / 3.0, 1e-12);
  EXPECT_NEAR(c.max_abs_error, 0.03, 1e-12);
  EXPECT_NEAR(c.mean_abs_error, (0.03 + (d24 - 5.0)) / 3.0, 1e-12);
  EXPECT_NEAR(c.mean_reference_sigma, (0.005 + 0.003 + 0.004) / 3.0, 1e-12);
  ASSERT_TRUE(c.regression.has_value());
  const double sxy = 3.0 * 3.03 + 4.0 * 4.0 + 5.0 * d24;
  const double sxx = 3.03 * 3.03 + 16.0 + d24 * d24;
  EXPECT_NEAR(c.regression->slope, sxy / sxx, 1e-12);
  ASSERT_TRUE(c.helmert.has_value());
  EXPECT_EQ(c.helmert->residuals.size(), 3u);
  EXPECT_FALSE(c.helmert->leave_one_out_rms.has_value());  // 3 tags only.

  const Json j = c.ToJson();
  EXPECT_EQ(j.at("num_tags_matched").AsInt(), 3);
  EXPECT_NEAR(j.at("mean_abs_relative_error").AsDouble(),
              c.mean_abs_relative_error, 1e-15);
  EXPECT_NEAR(j.at("slope").AsDouble(), c.regression->slope, 1e-15);
  EXPECT_TRUE(j.at("r2").is_number());
}

TEST(CompareWithReference, TooFewTags) {
  const GcpComparison none = CompareWithReference({}, {Gcp(1, 0, 0, 0, 0)});
  EXPECT_TRUE(none.pairs.empty());
  EXPECT_FALSE(none.regression.has_value());
  EXPECT_FALSE(none.helmert.has_value());
  const Json j = none.ToJson();
  EXPECT_EQ(j.at("num_tags_matched").AsInt(), 0);
  EXPECT_TRUE(j.at("slope").is_null());
  EXPECT_TRUE(j.at("mean_abs_relative_error").is_null());
  EXPECT_TRUE(j.at("helmert").is_null());
  const GcpComparison two = CompareWithReference(
      {{1, Eigen::Vector3d(0, 0, 0)}, {2, Eigen::Vector3d(1, 0, 0)}},
      {Gcp(1, 0, 0, 0, 0), Gcp(2, 2, 0, 0, 0)});
  ASSERT_EQ(two.pairs.size(), 1u);
  EXPECT_NEAR(two.regression->slope, 0.5, 1e-12);
  EXPECT_NEAR(two.mean_abs_relative_error, 0.5, 1e-12);
  EXPECT_FALSE(two.helmert.has_value());  // Needs 3 non-collinear tags.
}

TEST(FitHelmert, RecoversSimilarityAndLeaveOneOut) {
  const Sim3d truth(
      2.5,
      Eigen::Quaterniond(
          Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
      Eigen::Vector3d(500000.0, 4000000.0, 12.0));  // UTM-like offsets.
  std::map<int, Eigen::Vector3d> estimated, reference;
  const Eigen::Vector3d pts[5] = {
      {0, 0, 0}, {2, 0, 0.1}, {2, 2, 0}, {0, 2, -0.1}, {1, 1, 0.05}};
  for (int k = 0; k < 5; ++k) {
    estimated[k] = pts[k];
    reference[k] = truth * pts[k];
  }
  // Tag 4 (the centre) surveyed 10 cm off along x.
  reference[4].x() += 0.1;
  const auto fit = FitHelmert(estimated, reference);
  ASSERT_TRUE(fit.has_value());
  ASSERT_EQ(fit->residuals.size(), 5u);
  // Leaving tag 4 out, the other four fit exactly, so its check-point
  // residual is the full 10 cm; theirs, fitted with tag 4 left in,
  // see the disturbance spread over them.
  ASSERT_TRUE(fit->residuals[4].leave_one_out.has_value());
  EXPECT_LT(
      (*fit->residuals[4].leave_one_out - Eigen::Vector3d(0.1, 0, 0)).norm(),
      1e-6);
  EXPECT_GT(fit->residuals[4].residual.norm(), 0.05);
  EXPECT_LT(fit->residuals[4].residual.norm(), 0.1);
  EXPECT_GT(fit->residuals[4].residual.x(), 0.0);  // Towards the survey.
  ASSERT_TRUE(fit->leave_one_out_rms.has_value());
  EXPECT_GT(*fit->leave_one_out_rms, fit->rms);
  // Without the disturbance the fit is exact.
  reference[4] = truth * pts[4];
  const auto exact = FitHelmert(estimated, reference);
  ASSERT_TRUE(exact.has_value());
  EXPECT_NEAR(exact->reference_from_model.scale, 2.5, 1e-9);
  EXPECT_LT(exact->rms, 1e-6);
  EXPECT_LT(
      exact->reference_from_model.rotation.angularDistance(truth.rotation),
      1e-9);
}

}  // namespace
}  // namespace dcslam
