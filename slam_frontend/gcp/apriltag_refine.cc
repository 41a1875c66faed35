#include "slam_frontend/gcp/apriltag_refine.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace dcslam {
namespace {

// Profile sampling step along the edge normal, pixels.
constexpr double kProfileStep = 0.25;
// Search range along the normal: this fraction of a cell, clamped to
// [kMinRange, kMaxRange] pixels. Half a cell away lies the next edge (data
// bits inside, the white border's outer edge outside).
constexpr double kRangeCellFraction = 0.45;
constexpr double kMinRange = 0.75;
constexpr double kMaxRange = 4.0;
// A profile must rise by this many grey levels to count as an edge sample;
// in linear light (sRGB decoded) dark steps are compressed, e.g. sRGB
// 10 -> 45 becomes 0.8 -> 6.6, hence the lower bound there.
constexpr double kMinContrast = 8.0;
constexpr double kMinLinearContrast = 2.5;

struct Line {
  Eigen::Vector2d point;
  Eigen::Vector2d normal;  // Unit; the line is normal.dot(x - point) = 0.
};

// The image and the grey-level mapping it is sampled through.
struct Samples {
  const cv::Mat& image;
  const std::array<double, 256>* to_linear;
};

// Bilinear interpolation at COLMAP coordinates (pixel (r, c) has its centre
// at (c + 0.5, r + 0.5)); false where a neighbour is missing.
bool Interpolate(const Samples& samples, const Eigen::Vector2d& p,
                 double* value) {
  const cv::Mat& image = samples.image;
  const double x = p.x() - 0.5, y = p.y() - 0.5;
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= image.cols || y0 + 1 >= image.rows) {
    return false;
  }
  const double fx = x - x0, fy = y - y0;
  const uint8_t* row0 = image.ptr<uint8_t>(y0);
  const uint8_t* row1 = image.ptr<uint8_t>(y0 + 1);
  auto level = [&](uint8_t v) {
    return samples.to_linear ? (*samples.to_linear)[v] : double(v);
  };
  *value = (1 - fy) * ((1 - fx) * level(row0[x0]) + fx * level(row0[x0 + 1])) +
           fy * ((1 - fx) * level(row1[x0]) + fx * level(row1[x0 + 1]));
  return true;
}

// Signed distance along `outward` from `base` to the edge: the centroid of
// the profile's derivative in the direction `rise` (+1: brighter outward),
// recomputed within 3 spreads of the first centroid so that noise far from
// the edge (stronger on the bright side after sRGB decoding) does not pull.
bool EdgeOffset(const Samples& image, const Eigen::Vector2d& base,
                const Eigen::Vector2d& outward, double rise, double range,
                double* offset) {
  double previous = 0;
  if (!Interpolate(image, base - range * outward, &previous)) return false;
  std::vector<std::pair<double, double>> samples;  // (position, derivative)
  for (double n = -range + kProfileStep; n <= range + 1e-9; n += kProfileStep) {
    double value = 0;
    if (!Interpolate(image, base + n * outward, &value)) return false;
    const double derivative = rise * (value - previous);
    previous = value;
    if (derivative <= 0) continue;  // Noise or a neighbouring edge.
    samples.emplace_back(n - 0.5 * kProfileStep, derivative);
  }
  double center = 0, bound = 2 * range;
  for (int pass = 0; pass < 2; ++pass) {
    double weight_sum = 0, moment = 0, second = 0;
    for (const auto& [n, d] : samples) {
      if (std::abs(n - center) > bound) continue;
      weight_sum += d;
      moment += d * n;
      second += d * n * n;
    }
    if (weight_sum < (image.to_linear ? kMinLinearContrast : kMinContrast)) {
      return false;
    }
    center = moment / weight_sum;
    const double spread =
        std::sqrt(std::max(0.0, second / weight_sum - center * center));
    bound = std::max(3.0 * spread, 1.0);
  }
  *offset = center;
  return true;
}

// Total least squares line through edge points sampled from a to b.
bool FitEdge(const Samples& image, const Eigen::Vector2d& a,
             const Eigen::Vector2d& b, const Eigen::Vector2d& center,
             double rise, double range, Line* line) {
  const double length = (b - a).norm();
  // Keep the profiles clear of the perpendicular edges near the corners.
  const double margin = range + 1.0;
  if (length < 2 * margin + 4) return false;
  const Eigen::Vector2d direction = (b - a) / length;
  Eigen::Vector2d outward(direction.y(), -direction.x());
  if (outward.dot(0.5 * (a + b) - center) < 0) outward = -outward;

  const int num_samples = static_cast<int>(length - 2 * margin) + 1;
  std::vector<Eigen::Vector2d> points;
  for (int s = 0; s < num_samples; ++s) {
    const double t = margin + (length - 2 * margin) * (s + 0.5) / num_samples;
    const Eigen::Vector2d base = a + t * direction;
    double offset = 0;
    if (EdgeOffset(image, base, outward, rise, range, &offset)) {
      points.push_back(base + offset * outward);
    }
  }
  if (static_cast<int>(points.size()) < std::max(4, num_samples / 2)) {
    return false;
  }

  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) mean += p;
  mean /= points.size();
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) {
    scatter += (p - mean) * (p - mean).transpose();
  }
  // Eigenvalues ascending: the first eigenvector is the normal.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  line->point = mean;
  line->normal = solver.eigenvectors().col(0);
  return true;
}

bool Intersect(const Line& l0, const Line& l1, Eigen::Vector2d* point) {
  Eigen::Matrix2d a;
  a << l0.normal.transpose(), l1.normal.transpose();
  const Eigen::Vector2d b(l0.normal.dot(l0.point), l1.normal.dot(l1.point));
  if (std::abs(a.determinant()) < 1e-6) return false;
  *point = a.inverse() * b;
  return true;
}

// One refinement pass; false if any edge or corner fails.
bool RefineOnce(const Samples& gray8, int width_at_border, double rise,
                std::array<Eigen::Vector2d, 4>* corners) {
  const std::array<Eigen::Vector2d, 4>& c = *corners;
  double min_side = (c[1] - c[0]).norm();
  for (int i = 1; i < 4; ++i) {
    min_side = std::min(min_side, (c[(i + 1) % 4] - c[i]).norm());
  }
  const double range = std::clamp(
      kRangeCellFraction * min_side / width_at_border, kMinRange, kMaxRange);
  const Eigen::Vector2d center = QuadCenter(c);
  std::array<Line, 4> lines;  // lines[i] runs from corner i to i + 1.
  for (int i = 0; i < 4; ++i) {
    if (!FitEdge(gray8, c[i], c[(i + 1) % 4], center, rise, range, &lines[i])) {
      return false;
    }
  }
  std::array<Eigen::Vector2d, 4> refined;
  for (int k = 0; k < 4; ++k) {
    if (!Intersect(lines[(k + 3) % 4], lines[k], &refined[k]) ||
        (refined[k] - c[k]).norm() > range) {
      return false;
    }
  }
  *corners = refined;
  return true;
}

}  // namespace

bool RefineAprilTagCorners(const cv::Mat& gray8, int width_at_border,
                           bool reversed_border,
                           std::array<Eigen::Vector2d, 4>* corners,
                           const std::array<double, 256>* to_linear) {
  if (gray8.empty() || gray8.type() != CV_8UC1 || width_at_border <= 0) {
    return false;
  }
  // Classic families: black border inside, white ring outside.
  const double rise = reversed_border ? -1.0 : 1.0;
  std::array<Eigen::Vector2d, 4> refined = *corners;
  // The second pass re-centres the profiles on the refined edges.
  for (int pass = 0; pass < 2; ++pass) {
    if (!RefineOnce({gray8, to_linear}, width_at_border, rise, &refined)) {
      return false;
    }
  }
  *corners = refined;
  return true;
}

const std::array<double, 256>& SrgbToLinearTable() {
  static const std::array<double, 256> table = [] {
    std::array<double, 256> t;
    for (int v = 0; v < 256; ++v) {
      const double c = v / 255.0;
      t[v] = 255.0 *
             (c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

Eigen::Vector2d QuadCenter(const std::array<Eigen::Vector2d, 4>& corners) {
  const Eigen::Vector3d d0 =
      corners[0].homogeneous().cross(corners[2].homogeneous());
  const Eigen::Vector3d d1 =
      corners[1].homogeneous().cross(corners[3].homogeneous());
  const Eigen::Vector3d p = d0.cross(d1);
  if (std::abs(p.z()) < 1e-12) {
    return 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
  }
  return p.hnormalized();
}

}  // namespace dcslam
