#include "slam_frontend/features/stereo_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

// Right keypoints by level-0 image row: row r lists (ascending) every right
// keypoint whose band y +- 2 * scale(octave) covers [r, r + 1).
class RowIndex {
 public:
  RowIndex(const OrbFeatures& right, int rows) : start_(rows + 1, 0) {
    const auto band = [&](const OrbKeypoint& kp) {
      const double r = 2.0 * right.pyramid.scales[kp.octave];
      const int lo = static_cast<int>(std::floor(kp.pt.y() - r));
      const int hi = static_cast<int>(std::floor(kp.pt.y() + r));
      return std::make_pair(std::max(lo, 0), std::min(hi, rows - 1));
    };
    for (const OrbKeypoint& kp : right.keypoints) {
      const auto [lo, hi] = band(kp);
      for (int r = lo; r <= hi; ++r) ++start_[r + 1];
    }
    for (int r = 0; r < rows; ++r) start_[r + 1] += start_[r];
    items_.resize(start_[rows]);
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t j = 0; j < right.keypoints.size(); ++j) {
      const auto [lo, hi] = band(right.keypoints[j]);
      for (int r = lo; r <= hi; ++r) items_[fill[r]++] = static_cast<int>(j);
    }
  }
  const int* begin(int row) const { return items_.data() + start_[row]; }
  const int* end(int row) const { return items_.data() + start_[row + 1]; }

 private:
  std::vector<int> start_;
  std::vector<int> items_;
};

// Bounds of StereoMatcherOptions, so the SAD buffers live on the stack.
constexpr int kMaxHalfWindow = 15;
constexpr int kMaxRange = 64;
constexpr int kMaxColumns = 2 * (kMaxRange + kMaxHalfWindow) + 1;

struct SadFit {
  double x_right = 0.0;  // Level pixel index (sub-pixel) of the match.
  // Zero-mean SAD at the best integer shift over the left patch's own
  // zero-mean absolute sum: comparable between flat and contrasty patches.
  double relative_cost = 0.0;
};

// Slides the (2w+1)^2 patch of `left` at (xl, y) over `right` at
// (xr0 + d, y), |d| <= range, comparing zero-mean patches (robust to a gain
// offset between the cameras and, unlike ORB-SLAM's centre-pixel offset, to
// that pixel's noise). Fits a parabola through the minimum and its
// neighbours; false if the minimum is on the border of the search, the
// patches do not fit or the left patch is flat.
bool FitSad(const cv::Mat& left, const cv::Mat& right, int xl, int y, int xr0,
            int w, int range, SadFit* fit) {
  if (y - w < 0 || y + w >= left.rows || y + w >= right.rows) return false;
  if (xl - w < 0 || xl + w >= left.cols) return false;
  if (xr0 - range - w < 0 || xr0 + range + w >= right.cols) return false;
  const int n = (2 * w + 1) * (2 * w + 1);
  // Column sums of the right band, to get every shifted patch's sum.
  const int num_cols = 2 * (range + w) + 1;
  std::array<int, kMaxColumns> col_sum;
  std::fill(col_sum.begin(), col_sum.begin() + num_cols, 0);
  int64_t left_sum = 0;
  for (int v = -w; v <= w; ++v) {
    const uchar* l = left.ptr<uchar>(y + v) + xl;
    const uchar* r = right.ptr<uchar>(y + v) + xr0 - range - w;
    for (int u = -w; u <= w; ++u) left_sum += l[u];
    for (int c = 0; c < num_cols; ++c) col_sum[c] += r[c];
  }
  std::array<int64_t, 2 * kMaxRange + 1> cost;
  for (int d = -range; d <= range; ++d) {
    int64_t right_sum = 0;
    for (int c = d + range; c < d + range + 2 * w + 1; ++c) {
      right_sum += col_sum[c];
    }
    // n * (L - mean L) - n * (R - mean R), kept integer.
    const int offset = static_cast<int>(left_sum - right_sum);
    int64_t sad = 0;
    for (int v = -w; v <= w; ++v) {
      const uchar* l = left.ptr<uchar>(y + v) + xl;
      const uchar* r = right.ptr<uchar>(y + v) + xr0 + d;
      int row = 0;
      for (int u = -w; u <= w; ++u) {
        row += std::abs(n * (l[u] - r[u]) - offset);
      }
      sad += row;
    }
    cost[d + range] = sad;
  }
  const int num_shifts = 2 * range + 1;
  const int best = static_cast<int>(
      std::min_element(cost.begin(), cost.begin() + num_shifts) - cost.begin());
  if (best == 0 || best == num_shifts - 1) return false;
  const double c1 = cost[best - 1], c2 = cost[best], c3 = cost[best + 1];
  const double denom = 2.0 * (c1 + c3 - 2.0 * c2);
  if (denom <= 0.0) return false;  // Flat: no texture along the row.
  const double delta = (c1 - c3) / denom;
  if (delta < -1.0 || delta > 1.0) return false;
  int64_t contrast = 0;
  for (int v = -w; v <= w; ++v) {
    const uchar* l = left.ptr<uchar>(y + v) + xl;
    for (int u = -w; u <= w; ++u) {
      contrast += std::abs(n * l[u] - static_cast<int>(left_sum));
    }
  }
  if (contrast == 0) return false;
  fit->x_right = xr0 + (best - range) + delta;
  fit->relative_cost = static_cast<double>(cost[best]) / contrast;
  return true;
}

// The right keypoint in the row band with octave within +-1, u in
// [min_u, max_u] and the smallest Hamming distance below max_distance
// (first of equals); -1 if none.
int BestRightMatch(const OrbFeatures& left, const OrbFeatures& right, size_t i,
                   const int* begin, const int* end, double min_u, double max_u,
                   int max_distance) {
  const OrbKeypoint& kl = left.keypoints[i];
  int best_dist = max_distance;
  int best_j = -1;
  for (const int* it = begin; it != end; ++it) {
    const OrbKeypoint& kr = right.keypoints[*it];
    if (std::abs(kr.octave - kl.octave) > 1) continue;
    if (kr.pt.x() < min_u || kr.pt.x() > max_u) continue;
    const int dist =
        HammingDistance(left.descriptors[i], right.descriptors[*it]);
    if (dist < best_dist) {
      best_dist = dist;
      best_j = *it;
    }
  }
  return best_j;
}

// Unmatches the fits whose relative SAD exceeds factor * median (no scale to
// it when the median is 0, e.g. noiseless synthetic images).
void RejectOutliers(const std::vector<std::pair<double, int>>& costs,
                    double factor, StereoMatches* out) {
  out->num_matches = static_cast<int>(costs.size());
  if (costs.empty()) return;
  std::vector<double> sorted(costs.size());
  for (size_t k = 0; k < costs.size(); ++k) sorted[k] = costs[k].first;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2,
                   sorted.end());
  const double median = sorted[sorted.size() / 2];
  if (median <= 0.0) return;
  for (const auto& [cost, i] : costs) {
    if (cost > factor * median) {
      out->u_right[i] = -1.f;
      out->depth[i] = -1.f;
      out->right_index[i] = -1;
      --out->num_matches;
    }
  }
}

void CheckFeatures(const OrbFeatures& f, const char* side) {
  DCSLAM_CHECK(f.keypoints.size() == f.descriptors.size(),
               "MatchStereo: " << side << " has " << f.keypoints.size()
                               << " keypoints but " << f.descriptors.size()
                               << " descriptors");
  DCSLAM_CHECK(!f.pyramid.levels.empty() &&
                   f.pyramid.levels.size() == f.pyramid.scales.size(),
               "MatchStereo: " << side << " has no image pyramid");
  for (const OrbKeypoint& kp : f.keypoints) {
    DCSLAM_CHECK(
        kp.octave >= 0 && kp.octave < static_cast<int>(f.pyramid.levels.size()),
        "MatchStereo: " << side << " keypoint octave " << kp.octave
                        << " outside the pyramid");
    DCSLAM_CHECK(kp.pt.allFinite(),
                 "MatchStereo: " << side << " keypoint is not finite");
  }
}

void CheckInputs(const OrbFeatures& left, const OrbFeatures& right,
                 double focal_length_px, double baseline_m,
                 const StereoMatcherOptions& options) {
  options.Check();
  DCSLAM_CHECK(
      std::isfinite(focal_length_px) && focal_length_px > 0.0,
      "MatchStereo: focal length must be > 0, got " << focal_length_px);
  DCSLAM_CHECK(std::isfinite(baseline_m) && baseline_m > 0.0,
               "MatchStereo: baseline must be > 0, got " << baseline_m);
  CheckFeatures(left, "left");
  CheckFeatures(right, "right");
  DCSLAM_CHECK(left.pyramid.scales == right.pyramid.scales,
               "MatchStereo: left and right pyramids differ in scales");
  DCSLAM_CHECK(left.pyramid.levels[0].size() == right.pyramid.levels[0].size(),
               "MatchStereo: left and right images differ in size");
}

}  // namespace

void StereoMatcherOptions::Check() const {
  DCSLAM_CHECK(max_descriptor_distance >= 1 && max_descriptor_distance <= 257,
               "Stereo: max_descriptor_distance must be in [1, 257], got "
                   << max_descriptor_distance);
  DCSLAM_CHECK(
      sad_window_half_size >= 1 && sad_window_half_size <= kMaxHalfWindow,
      "Stereo: sad_window_half_size must be in [1, "
          << kMaxHalfWindow << "], got " << sad_window_half_size);
  DCSLAM_CHECK(sad_search_half_range >= 1 && sad_search_half_range <= kMaxRange,
               "Stereo: sad_search_half_range must be in [1, "
                   << kMaxRange << "], got " << sad_search_half_range);
  DCSLAM_CHECK(outlier_median_factor > 0.0,
               "Stereo: outlier_median_factor must be > 0, got "
                   << outlier_median_factor);
  DCSLAM_CHECK(min_depth_m >= 0.0 && max_depth_m >= 0.0,
               "Stereo: depth bounds must be >= 0, got " << min_depth_m << ", "
                                                         << max_depth_m);
  DCSLAM_CHECK(max_depth_m == 0.0 || max_depth_m > min_depth_m,
               "Stereo: max_depth_m " << max_depth_m
                                      << " must exceed min_depth_m "
                                      << min_depth_m);
}

StereoMatches MatchStereo(const OrbFeatures& left, const OrbFeatures& right,
                          double focal_length_px, double baseline_m,
                          const StereoMatcherOptions& options) {
  CheckInputs(left, right, focal_length_px, baseline_m, options);
  const double fb = focal_length_px * baseline_m;
  double max_disparity = focal_length_px;  // Depth >= baseline.
  if (options.min_depth_m > 0.0) {
    max_disparity = std::min(max_disparity, fb / options.min_depth_m);
  }
  const double min_disparity =
      options.max_depth_m > 0.0 ? fb / options.max_depth_m : 0.0;

  const int rows = left.pyramid.levels[0].rows;
  const RowIndex index(right, rows);
  const size_t n = left.keypoints.size();
  StereoMatches out;
  out.u_right.assign(n, -1.f);
  out.depth.assign(n, -1.f);
  out.right_index.assign(n, -1);
  std::vector<std::pair<double, int>> costs;  // (relative SAD, left index)
  for (size_t i = 0; i < n; ++i) {
    const OrbKeypoint& kl = left.keypoints[i];
    const int row = static_cast<int>(std::floor(kl.pt.y()));
    if (row < 0 || row >= rows) continue;
    const double min_u = kl.pt.x() - max_disparity;
    const double max_u = kl.pt.x() - min_disparity;
    if (max_u < 0.0) continue;
    const int best_j =
        BestRightMatch(left, right, i, index.begin(row), index.end(row), min_u,
                       max_u, options.max_descriptor_distance);
    if (best_j < 0) continue;

    const double scale = left.pyramid.scales[kl.octave];
    const int xl = cvRound(kl.pt.x() / scale - 0.5);
    const int yl = cvRound(kl.pt.y() / scale - 0.5);
    const int xr0 = cvRound(right.keypoints[best_j].pt.x() / scale - 0.5);
    SadFit fit;
    if (!FitSad(left.pyramid.levels[kl.octave], right.pyramid.levels[kl.octave],
                xl, yl, xr0, options.sad_window_half_size,
                options.sad_search_half_range, &fit)) {
      continue;
    }
    double u_right = (fit.x_right + 0.5) * scale;
    double disparity = kl.pt.x() - u_right;
    if (disparity < min_disparity || disparity >= max_disparity) continue;
    if (disparity <= 0.0) {  // As ORB-SLAM2: far, but finite depth.
      disparity = 0.01;
      u_right = kl.pt.x() - disparity;
    }
    out.u_right[i] = static_cast<float>(u_right);
    out.depth[i] = static_cast<float>(fb / disparity);
    out.right_index[i] = best_j;
    costs.emplace_back(fit.relative_cost, static_cast<int>(i));
  }

  RejectOutliers(costs, options.outlier_median_factor, &out);
  return out;
}

}  // namespace dcslam
