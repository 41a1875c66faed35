#include "slam_frontend/matching/match_util.h"

#include <cmath>

#include "colmap_ext/util/check.h"

namespace dcslam {

RotationHistogram::RotationHistogram(int bins) {
  DCSLAM_CHECK(bins > 0, "RotationHistogram: bins must be > 0, got " << bins);
  bins_.resize(bins);
}

int RotationHistogram::Bin(float angle_diff_deg) const {
  if (!std::isfinite(angle_diff_deg)) return -1;
  double angle = std::fmod(static_cast<double>(angle_diff_deg), 360.0);
  if (angle < 0.0) angle += 360.0;
  const int num_bins = static_cast<int>(bins_.size());
  const long bin = std::lround(angle * num_bins / 360.0);
  return static_cast<int>(bin % num_bins);
}

void RotationHistogram::Add(float angle_diff_deg, uint32_t match) {
  const int bin = Bin(angle_diff_deg);
  if (bin < 0) {
    invalid_.push_back(match);
  } else {
    bins_[bin].push_back(match);
  }
}

std::vector<uint32_t> RotationHistogram::Rejected() const {
  // Three largest bins; strict comparisons keep the lower bin on ties.
  size_t max1 = 0, max2 = 0, max3 = 0;
  int ind1 = -1, ind2 = -1, ind3 = -1;
  for (int i = 0; i < static_cast<int>(bins_.size()); ++i) {
    const size_t s = bins_[i].size();
    if (s > max1) {
      max3 = max2;
      ind3 = ind2;
      max2 = max1;
      ind2 = ind1;
      max1 = s;
      ind1 = i;
    } else if (s > max2) {
      max3 = max2;
      ind3 = ind2;
      max2 = s;
      ind2 = i;
    } else if (s > max3) {
      max3 = s;
      ind3 = i;
    }
  }
  if (max2 < 0.1 * max1) {
    ind2 = ind3 = -1;
  } else if (max3 < 0.1 * max1) {
    ind3 = -1;
  }
  std::vector<uint32_t> rejected = invalid_;
  for (int i = 0; i < static_cast<int>(bins_.size()); ++i) {
    if (i == ind1 || i == ind2 || i == ind3) continue;
    rejected.insert(rejected.end(), bins_[i].begin(), bins_[i].end());
  }
  std::sort(rejected.begin(), rejected.end());
  return rejected;
}

}  // namespace dcslam
