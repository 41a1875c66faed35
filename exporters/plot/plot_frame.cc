// Ticks, option checks and the data-to-pixel mapping. Drawing is in plot.cc.
#include <algorithm>
#include <cmath>
#include <limits>

#include "colmap_ext/util/check.h"
#include "exporters/plot/plot.h"

namespace dcslam {
namespace {

// Coordinates beyond this are skipped like NaN, so spans stay finite.
constexpr double kMaxCoordinate = 1e300;

// Spans below this would overflow the pixels-per-unit scale.
constexpr double kMinSpan = 1e-200;

bool IsUsable(const Eigen::Vector2d& xy) {
  return std::abs(xy.x()) <= kMaxCoordinate &&
         std::abs(xy.y()) <= kMaxCoordinate;  // false for NaN too
}

void CheckRange(const std::optional<Eigen::Vector2d>& range, const char* name) {
  if (!range) return;
  const double lo = (*range)[0], hi = (*range)[1];
  DCSLAM_CHECK(std::abs(lo) <= kMaxCoordinate &&
                   std::abs(hi) <= kMaxCoordinate && hi - lo >= kMinSpan,
               "PlotOptions." << name << " must be finite with min < max, got ("
                              << lo << ", " << hi << ")");
}

void CheckSeries(const PlotSeries& s) {
  DCSLAM_CHECK(s.marker_size_px >= 0 && s.marker_size_px <= 1000,
               "plot series '" << s.label << "': marker_size_px must be in "
                               << "[0, 1000], got " << s.marker_size_px);
  DCSLAM_CHECK(s.bar_width >= 0 && std::isfinite(s.bar_width),
               "plot series '" << s.label
                               << "': bar_width must be finite and >= 0, got "
                               << s.bar_width);
  DCSLAM_CHECK(s.line_width_px > 0 && s.line_width_px <= 100,
               "plot series '" << s.label << "': line_width_px must be in "
                               << "(0, 100], got " << s.line_width_px);
}

// Margins around the axes box: room for tick labels, axis labels and title.
cv::Rect AxesArea(const PlotOptions& options) {
  const int left = options.y_label.empty() ? 85 : 110;
  const int right = 25;
  const int top = options.title.empty() ? 20 : 45;
  const int bottom = options.x_label.empty() ? 40 : 65;
  return cv::Rect(left, top, options.width_px - left - right,
                  options.height_px - top - bottom);
}

struct Bounds {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// The data's extent plus a 5% margin; a zero span is widened so the scale
// stays finite, and no data gives [0, 1].
Eigen::Vector2d RangeFromBounds(const Bounds& b) {
  if (!(b.lo <= b.hi)) return Eigen::Vector2d(0, 1);
  double lo = b.lo, hi = b.hi;
  if (hi - lo < kMinSpan) {
    const double pad = std::max(0.5, 1e-9 * std::abs(lo));
    lo -= pad;
    hi += pad;
  }
  const double margin = 0.05 * (hi - lo);
  return Eigen::Vector2d(lo - margin, hi + margin);
}

// Widens `range` around its centre to span `span`.
void Widen(double span, Eigen::Vector2d* range) {
  const double center = 0.5 * ((*range)[0] + (*range)[1]);
  *range = Eigen::Vector2d(center - 0.5 * span, center + 0.5 * span);
}

}  // namespace

cv::Scalar PlotColor(int index) {
  static const cv::Scalar kColors[] = {
      {180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
      {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {34, 189, 188}};
  const int n = sizeof(kColors) / sizeof(kColors[0]);
  return kColors[((index % n) + n) % n];
}

void PlotOptions::Check() const {
  DCSLAM_CHECK(
      width_px >= 200 && width_px <= 20000,
      "PlotOptions.width_px must be in [200, 20000], got " << width_px);
  DCSLAM_CHECK(
      height_px >= 150 && height_px <= 20000,
      "PlotOptions.height_px must be in [150, 20000], got " << height_px);
  CheckRange(x_range, "x_range");
  CheckRange(y_range, "y_range");
  for (const auto& [x, label] : x_tick_labels) {
    DCSLAM_CHECK(std::isfinite(x), "PlotOptions.x_tick_labels: position of '"
                                       << label << "' is not finite");
  }
}

std::vector<double> NiceTicks(double lo, double hi, int max_ticks) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi || max_ticks < 1) {
    return {};
  }
  if (lo == hi) return {lo};
  const double span = hi - lo;
  if (!std::isfinite(span)) return {};
  int exponent = static_cast<int>(std::floor(std::log10(span / max_ticks)));
  // Ascending steps 1, 2, 5 x 10^k; a fit comes within a few tries.
  for (int attempt = 0; attempt < 10; ++attempt, ++exponent) {
    // 10^|k| is exact for |k| <= 22, so dividing gives clean decimals.
    const double power = std::pow(10.0, std::abs(exponent));
    for (const double mantissa : {1.0, 2.0, 5.0}) {
      const double step = exponent >= 0 ? mantissa * power : mantissa / power;
      const double first = std::ceil(lo / step - 1e-9);
      const double last = std::floor(hi / step + 1e-9);
      if (!(last - first + 1 <= max_ticks)) continue;
      std::vector<double> ticks;
      for (int i = 0; i <= static_cast<int>(last - first); ++i) {
        const double multiple = (first + i) * mantissa;
        const double value =
            exponent >= 0 ? multiple * power : multiple / power;
        if (ticks.empty() || value > ticks.back()) ticks.push_back(value);
      }
      return ticks;
    }
  }
  return {};
}

double BarWidth(const PlotSeries& series) {
  if (series.bar_width > 0) return series.bar_width;
  std::vector<double> xs;
  for (const Eigen::Vector2d& xy : series.xy) {
    if (IsUsable(xy)) xs.push_back(xy.x());
  }
  std::sort(xs.begin(), xs.end());
  double spacing = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < xs.size(); ++i) {
    if (xs[i] > xs[i - 1]) spacing = std::min(spacing, xs[i] - xs[i - 1]);
  }
  return std::isfinite(spacing) ? 0.8 * spacing : 0.8;
}

PlotFrame::PlotFrame(const std::vector<PlotSeries>& series,
                     const PlotOptions& options)
    : area_(AxesArea(options)) {
  options.Check();
  Bounds x, y;
  for (const PlotSeries& s : series) {
    CheckSeries(s);
    const bool bars = s.style == PlotSeries::Style::kBars;
    const double half_width = bars ? 0.5 * BarWidth(s) : 0;
    for (const Eigen::Vector2d& xy : s.xy) {
      if (!IsUsable(xy)) continue;
      x.Add(xy.x() - half_width);
      x.Add(xy.x() + half_width);
      y.Add(xy.y());
      if (bars) y.Add(0);
    }
  }
  x_range_ = options.x_range ? *options.x_range : RangeFromBounds(x);
  y_range_ = options.y_range ? *options.y_range : RangeFromBounds(y);
  if (options.equal_axes) {
    const double units_per_px =
        std::max((x_range_[1] - x_range_[0]) / area_.width,
                 (y_range_[1] - y_range_[0]) / area_.height);
    if ((x_range_[1] - x_range_[0]) / area_.width < units_per_px) {
      Widen(units_per_px * area_.width, &x_range_);
    }
    if ((y_range_[1] - y_range_[0]) / area_.height < units_per_px) {
      Widen(units_per_px * area_.height, &y_range_);
    }
  }
}

Eigen::Vector2d PlotFrame::ToPixel(const Eigen::Vector2d& xy) const {
  return Eigen::Vector2d(
      area_.x + (xy.x() - x_range_[0]) * x_scale(),
      area_.y + area_.height - (xy.y() - y_range_[0]) * y_scale());
}

}  // namespace dcslam
