#include "colmap_ext/geometry/alignment.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {

bool EstimateAlignment(AlignmentModel model,
                       const std::vector<Eigen::Vector3d>& src,
                       const std::vector<Eigen::Vector3d>& dst,
                       const std::vector<double>& weights,
                       Sim3d* dst_from_src) {
  const size_t n = src.size();
  const size_t min_points = model == AlignmentModel::kRotation ? 2 : 3;
  if (n < min_points || dst.size() != n) return false;
  if (!weights.empty() && weights.size() != n) return false;

  double total_weight = 0.0;
  Eigen::Vector3d mean_src = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_dst = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!(w >= 0.0)) return false;
    total_weight += w;
    mean_src += w * src[i];
    mean_dst += w * dst[i];
  }
  if (total_weight <= 0.0) return false;
  if (model == AlignmentModel::kRotation) {
    mean_src.setZero();
    mean_dst.setZero();
  } else {
    mean_src /= total_weight;
    mean_dst /= total_weight;
  }

  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double var_src = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Eigen::Vector3d s = src[i] - mean_src;
    cov += w * (dst[i] - mean_dst) * s.transpose();
    var_src += w * s.squaredNorm();
  }
  cov /= total_weight;
  var_src /= total_weight;
  if (var_src < 1e-24) return false;

  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  // Rank < 2 leaves the rotation about the point line undetermined.
  if (sv(1) <= 1e-12 * std::max(1.0, sv(0))) return false;
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) {
    s(2, 2) = -1.0;
  }
  const Eigen::Matrix3d r = svd.matrixU() * s * svd.matrixV().transpose();
  double scale = 1.0;
  if (model == AlignmentModel::kSim3) {
    scale = (sv.asDiagonal() * s).trace() / var_src;
    if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  }
  dst_from_src->scale = scale;
  dst_from_src->rotation = Eigen::Quaterniond(r).normalized();
  dst_from_src->translation =
      model == AlignmentModel::kRotation
          ? Eigen::Vector3d::Zero()
          : Eigen::Vector3d(mean_dst - scale * r * mean_src);
  return true;
}

void RansacAlignmentOptions::Check() const {
  DCSLAM_CHECK(max_error > 0, "RANSAC max_error must be > 0");
  DCSLAM_CHECK(confidence > 0 && confidence < 1,
               "RANSAC confidence must be in (0, 1)");
  DCSLAM_CHECK(min_inlier_ratio >= 0 && min_inlier_ratio <= 1,
               "RANSAC min_inlier_ratio must be in [0, 1]");
  DCSLAM_CHECK(max_num_trials >= min_num_trials && min_num_trials > 0,
               "RANSAC needs 0 < min_num_trials <= max_num_trials");
}

namespace {

size_t CountInliers(const std::vector<Eigen::Vector3d>& src,
                    const std::vector<Eigen::Vector3d>& dst, const Sim3d& t,
                    double max_error, std::vector<char>* mask) {
  mask->assign(src.size(), 0);
  size_t count = 0;
  const double max_sq = max_error * max_error;
  for (size_t i = 0; i < src.size(); ++i) {
    if ((dst[i] - t * src[i]).squaredNorm() <= max_sq) {
      (*mask)[i] = 1;
      ++count;
    }
  }
  return count;
}

bool RefitOnInliers(AlignmentModel model,
                    const std::vector<Eigen::Vector3d>& src,
                    const std::vector<Eigen::Vector3d>& dst,
                    const std::vector<char>& mask, Sim3d* t) {
  std::vector<double> w(mask.begin(), mask.end());
  return EstimateAlignment(model, src, dst, w, t);
}

}  // namespace

RansacAlignmentResult EstimateAlignmentRansac(
    AlignmentModel model, const std::vector<Eigen::Vector3d>& src,
    const std::vector<Eigen::Vector3d>& dst,
    const RansacAlignmentOptions& options) {
  options.Check();
  RansacAlignmentResult result;
  const size_t n = src.size();
  const size_t sample_size = model == AlignmentModel::kRotation ? 2 : 3;
  if (n < sample_size || dst.size() != n) return result;

  std::mt19937_64 rng(options.random_seed);
  std::uniform_int_distribution<size_t> pick(0, n - 1);
  std::vector<char> mask;
  std::vector<Eigen::Vector3d> s_src(sample_size), s_dst(sample_size);
  int max_trials = options.max_num_trials;
  for (int trial = 0; trial < max_trials; ++trial) {
    ++result.num_trials;
    std::vector<size_t> idx;
    while (idx.size() < sample_size) {
      const size_t k = pick(rng);
      if (std::find(idx.begin(), idx.end(), k) == idx.end()) idx.push_back(k);
    }
    for (size_t k = 0; k < sample_size; ++k) {
      s_src[k] = src[idx[k]];
      s_dst[k] = dst[idx[k]];
    }
    Sim3d candidate;
    if (!EstimateAlignment(model, s_src, s_dst, {}, &candidate)) continue;
    const size_t count =
        CountInliers(src, dst, candidate, options.max_error, &mask);
    if (count > result.num_inliers) {
      result.num_inliers = count;
      result.inlier_mask = mask;
      result.dst_from_src = candidate;
      // Adaptive stopping: trials needed to draw one all-inlier sample.
      const double ratio = static_cast<double>(count) / n;
      const double p_good = std::pow(ratio, static_cast<double>(sample_size));
      if (p_good >= 1.0) {
        max_trials = std::min(max_trials, options.min_num_trials);
      } else if (p_good > 0.0) {
        const double needed =
            std::log(1.0 - options.confidence) / std::log(1.0 - p_good);
        max_trials = std::min(
            options.max_num_trials,
            std::max(options.min_num_trials, static_cast<int>(needed) + 1));
      }
    }
  }
  if (result.num_inliers < sample_size ||
      result.num_inliers < options.min_inlier_ratio * n) {
    return result;
  }
  // Local optimization: refit and re-classify until stable.
  for (int iter = 0; iter < 10; ++iter) {
    Sim3d refined;
    if (!RefitOnInliers(model, src, dst, result.inlier_mask, &refined)) break;
    const size_t count =
        CountInliers(src, dst, refined, options.max_error, &mask);
    if (count < result.num_inliers) break;
    const bool same = mask == result.inlier_mask;
    result.dst_from_src = refined;
    result.inlier_mask = mask;
    result.num_inliers = count;
    if (same) break;
  }
  double sum_sq = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (result.inlier_mask[i]) {
      sum_sq += (dst[i] - result.dst_from_src * src[i]).squaredNorm();
    }
  }
  result.rmse = std::sqrt(sum_sq / result.num_inliers);
  result.success = true;
  return result;
}

}  // namespace dcslam
