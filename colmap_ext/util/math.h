// Order statistics used by robust estimators (as COLMAP's util/math.h).
#pragma once

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace dcslam {

// The q-quantile (0 <= q <= 1) as the element of rank floor(q * n), clamped
// to the last; 0 for an empty input. Takes a copy, as nth_element reorders.
inline double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const size_t k =
      std::min(values.size() - 1, static_cast<size_t>(q * values.size()));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// The upper median (element of rank n / 2); 0 for an empty input.
inline double Median(std::vector<double> values) {
  return Quantile(std::move(values), 0.5);
}

}  // namespace dcslam
