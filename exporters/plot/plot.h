// A small plotter for report figures (scatter, line and bar charts) drawn
// with OpenCV only, because the report machines have no matplotlib.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace dcslam {

struct PlotSeries {
  enum class Style { kPoints, kLine, kBars };

  std::string label;  // empty: not listed in the legend
  // Non-finite points (and |coordinate| > 1e300) are skipped; a line breaks
  // there. Bars are centred at x with height y.
  std::vector<Eigen::Vector2d> xy;
  Style style = Style::kPoints;
  cv::Scalar color = cv::Scalar(0, 0, 0);  // BGR
  double marker_size_px = 5;               // marker diameter (kPoints)
  double line_width_px = 2;                // kLine
  // kBars: bar width in data units; 0 picks it from the x spacing
  // (BarWidth), e.g. set it for side-by-side bars of several series.
  double bar_width = 0;
};

// A distinct colour (BGR) for the index-th series, cycling through 8.
cv::Scalar PlotColor(int index);

struct PlotOptions {
  std::string title, x_label, y_label;
  int width_px = 900, height_px = 700;
  // Same data units per pixel on x and y (for top views): the axis that
  // would be denser is widened around its centre.
  bool equal_axes = false;
  // (min, max); else the data's extent with a 5% margin.
  std::optional<Eigen::Vector2d> x_range, y_range;
  // If set, replaces the numeric x ticks (e.g. dataset names under bars).
  std::vector<std::pair<double, std::string>> x_tick_labels;
  bool legend = true;

  // Throws dcslam::Error naming the bad option.
  void Check() const;
};

// Ticks at multiples of a 1, 2 or 5 x 10^k step inside [lo, hi], the
// smallest such step giving at most max_ticks ticks. {lo} if lo == hi;
// empty if the range is not finite or lo > hi.
std::vector<double> NiceTicks(double lo, double hi, int max_ticks);

// Bar width of a kBars series: its bar_width if set, else 0.8 x the
// smallest spacing between distinct x values, or 0.8 if there is only one.
double BarWidth(const PlotSeries& series);

// The data-to-pixel mapping of one plot, as RenderPlot draws it.
class PlotFrame {
 public:
  // Checks the options and series; throws dcslam::Error on bad ones.
  PlotFrame(const std::vector<PlotSeries>& series, const PlotOptions& options);

  // Pixel coordinates (x right, y down; pixel centres at integers) of a data
  // point. Points outside the ranges map outside area().
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& xy) const;

  const cv::Rect& area() const { return area_; }  // the axes box in pixels
  const Eigen::Vector2d& x_range() const { return x_range_; }
  const Eigen::Vector2d& y_range() const { return y_range_; }
  double x_scale() const { return area_.width / (x_range_[1] - x_range_[0]); }
  double y_scale() const { return area_.height / (y_range_[1] - y_range_[0]); }

 private:
  cv::Rect area_;
  Eigen::Vector2d x_range_, y_range_;
};

// White background, light grey grid at nice ticks, tick labels, axis labels,
// title and a legend of the labelled series. Returns a CV_8UC3 image of
// width_px x height_px. Throws dcslam::Error for bad options or series.
cv::Mat RenderPlot(const std::vector<PlotSeries>& series,
                   const PlotOptions& options);

// Renders and writes a PNG atomically; throws dcslam::Error naming the path.
void WritePlotPng(const std::string& path,
                  const std::vector<PlotSeries>& series,
                  const PlotOptions& options);

}  // namespace dcslam
