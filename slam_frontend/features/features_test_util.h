// Synthetic test images for the feature tests (include only from *_test.cc).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace dcslam {

// Multi-scale value noise plus anti-aliased discs and polygons: corners and
// blobs at every pyramid level, no preferred direction.
inline cv::Mat MakeTexturedImage(int width, int height, uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&rng]() {
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  cv::Mat acc(height, width, CV_32FC1, cv::Scalar(0));
  const double cells[] = {80, 30, 12, 5, 2.5};
  const double amps[] = {1.0, 0.8, 0.7, 0.6, 0.5};
  for (int k = 0; k < 5; ++k) {
    cv::Mat coarse(static_cast<int>(height / cells[k]) + 3,
                   static_cast<int>(width / cells[k]) + 3, CV_32FC1);
    for (int r = 0; r < coarse.rows; ++r) {
      for (int c = 0; c < coarse.cols; ++c) {
        coarse.at<float>(r, c) = static_cast<float>(2 * uniform() - 1);
      }
    }
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
    acc += amps[k] * fine;
  }
  cv::Mat image;
  cv::normalize(acc, acc, 40, 215, cv::NORM_MINMAX);
  acc.convertTo(image, CV_8UC1);
  const int num_shapes = width * height / 800;
  for (int i = 0; i < num_shapes; ++i) {
    const cv::Point2d c(uniform() * width, uniform() * height);
    const double radius = 2.0 + 14.0 * uniform() * uniform();
    const cv::Scalar grey(255 * uniform());
    constexpr int kShift = 4;  // Sub-pixel drawing.
    auto fixed = [](double v) { return static_cast<int>(v * (1 << kShift)); };
    if (i % 2 == 0) {
      cv::circle(image, cv::Point(fixed(c.x), fixed(c.y)), fixed(radius), grey,
                 cv::FILLED, cv::LINE_AA, kShift);
    } else {
      std::vector<cv::Point> poly;
      const int corners = 3 + static_cast<int>(uniform() * 3);
      const double phase = uniform() * 6.283;
      for (int j = 0; j < corners; ++j) {
        const double a = phase + 6.283 * (j + 0.3 * uniform()) / corners;
        poly.emplace_back(fixed(c.x + radius * std::cos(a)),
                          fixed(c.y + radius * std::sin(a)));
      }
      cv::fillConvexPoly(image, poly, grey, cv::LINE_AA, kShift);
    }
  }
  return image;
}

}  // namespace dcslam
