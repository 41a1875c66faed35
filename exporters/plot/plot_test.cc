#include "exporters/plot/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

const cv::Scalar kRed(0, 0, 255);
const cv::Scalar kGreen(0, 160, 0);
const cv::Scalar kBlue(255, 0, 0);
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void ExpectTicks(double lo, double hi, int max_ticks,
                 const std::vector<double>& expected) {
  const std::vector<double> ticks = NiceTicks(lo, hi, max_ticks);
  ASSERT_EQ(ticks.size(), expected.size()) << lo << " " << hi;
  for (size_t i = 0; i < ticks.size(); ++i) {
    EXPECT_NEAR(ticks[i], expected[i], 1e-12 * std::max(1.0, expected[i]))
        << lo << " " << hi << " tick " << i;
  }
}

TEST(Plot, NiceTicks) {
  ExpectTicks(0, 10, 6, {0, 2, 4, 6, 8, 10});
  ExpectTicks(0, 10, 11, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  ExpectTicks(0, 1, 5, {0, 0.5, 1});
  ExpectTicks(-3.7, 12.2, 8, {-2, 0, 2, 4, 6, 8, 10, 12});
  ExpectTicks(0.001, 0.0047, 5, {0.001, 0.002, 0.003, 0.004});
  ExpectTicks(
      5e6, 5e6 + 300, 7,
      {5e6, 5e6 + 50, 5e6 + 100, 5e6 + 150, 5e6 + 200, 5e6 + 250, 5e6 + 300});
  ExpectTicks(-0.35, -0.05, 4, {-0.3, -0.2, -0.1});
  // Decimal steps give the nearest double to the decimal, not 0.30000000004.
  EXPECT_EQ(NiceTicks(0, 1, 11)[3], 0.3);
  ExpectTicks(3, 3, 5, {3});
  EXPECT_TRUE(NiceTicks(2, 1, 5).empty());
  EXPECT_TRUE(NiceTicks(kNaN, 1, 5).empty());
  EXPECT_TRUE(NiceTicks(0, kInf, 5).empty());
  EXPECT_TRUE(NiceTicks(-1e308, 1e308, 5).empty());  // span overflows
  for (int max_ticks = 2; max_ticks < 30; ++max_ticks) {
    EXPECT_LE(NiceTicks(-17.3, 1234.5, max_ticks).size(),
              static_cast<size_t>(max_ticks));
  }
}

bool IsRed(const cv::Vec3b& bgr) {
  return bgr[2] > 150 && bgr[1] < 120 && bgr[0] < 120;
}

// Centroid of the red pixels within `radius` of `center`; sets *count.
Eigen::Vector2d RedCentroid(const cv::Mat& image, const Eigen::Vector2d& center,
                            int radius, int* count) {
  Eigen::Vector2d sum(0, 0);
  *count = 0;
  for (int y = cvRound(center.y()) - radius; y <= center.y() + radius; ++y) {
    for (int x = cvRound(center.x()) - radius; x <= center.x() + radius; ++x) {
      if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) continue;
      if (!IsRed(image.at<cv::Vec3b>(y, x))) continue;
      sum += Eigen::Vector2d(x, y);
      ++*count;
    }
  }
  return *count > 0 ? Eigen::Vector2d(sum / *count) : sum;
}

// Serial on purpose: cv::Mat::forEach runs in parallel.
template <typename Predicate>
int CountPixels(const cv::Mat& image, Predicate predicate) {
  int count = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      count += predicate(image.at<cv::Vec3b>(y, x)) ? 1 : 0;
    }
  }
  return count;
}

int CountRed(const cv::Mat& image) { return CountPixels(image, IsRed); }

TEST(Plot, PointMarkersAtExpectedPixels) {
  PlotSeries points;
  points.xy = {{0, 0}, {10, 5}, {3, 4}, {7, 1}};
  points.color = kRed;
  points.marker_size_px = 9;
  PlotOptions options;
  options.title = "markers";
  options.x_label = "x [m]";
  options.y_label = "y [m]";
  const PlotFrame frame({points}, options);
  // Data extent plus 5% each side.
  EXPECT_NEAR(frame.x_range()[0], -0.5, 1e-12);
  EXPECT_NEAR(frame.x_range()[1], 10.5, 1e-12);
  EXPECT_NEAR(frame.y_range()[0], -0.25, 1e-12);
  EXPECT_NEAR(frame.y_range()[1], 5.25, 1e-12);
  const cv::Rect& area = frame.area();
  const Eigen::Vector2d p37 = frame.ToPixel({3, 4});
  EXPECT_NEAR(p37.x(), area.x + 3.5 / 11 * area.width, 1e-9);
  EXPECT_NEAR(p37.y(), area.y + area.height - 4.25 / 5.5 * area.height, 1e-9);

  const cv::Mat image = RenderPlot({points}, options);
  ASSERT_EQ(image.cols, 900);
  ASSERT_EQ(image.rows, 700);
  ASSERT_EQ(image.type(), CV_8UC3);
  int total = 0;
  for (const Eigen::Vector2d& xy : points.xy) {
    int count = 0;
    const Eigen::Vector2d expected = frame.ToPixel(xy);
    const Eigen::Vector2d centroid = RedCentroid(image, expected, 8, &count);
    EXPECT_GT(count, 30) << xy.transpose();
    EXPECT_LT((centroid - expected).norm(), 0.75) << xy.transpose();
    total += count;
  }
  EXPECT_EQ(CountRed(image), total);  // no red anywhere else
}

TEST(Plot, ExplicitRangesMapToTheAxesCorners) {
  PlotOptions options;
  options.x_range = Eigen::Vector2d(-2, 8);
  options.y_range = Eigen::Vector2d(100, 200);
  const PlotFrame frame({}, options);
  const cv::Rect& a = frame.area();
  EXPECT_NEAR(
      (frame.ToPixel({-2, 100}) - Eigen::Vector2d(a.x, a.y + a.height)).norm(),
      0, 1e-9);
  EXPECT_NEAR(
      (frame.ToPixel({8, 200}) - Eigen::Vector2d(a.x + a.width, a.y)).norm(), 0,
      1e-9);
  EXPECT_NEAR(frame.x_scale(), a.width / 10.0, 1e-12);
  EXPECT_NEAR(frame.y_scale(), a.height / 100.0, 1e-12);
}

TEST(Plot, EqualAxesGiveEqualScale) {
  PlotSeries track;
  track.style = PlotSeries::Style::kLine;
  track.xy = {{500000, 5400000}, {500100, 5400000}, {500100, 5400010}};
  PlotOptions options;
  const PlotFrame plain({track}, options);
  EXPECT_GT(plain.y_scale(), 5 * plain.x_scale());
  options.equal_axes = true;
  const PlotFrame equal({track}, options);
  EXPECT_NEAR(equal.x_scale(), equal.y_scale(), 1e-9 * equal.x_scale());
  // x (the wider extent) keeps its range; y is widened around its centre.
  EXPECT_EQ(equal.x_range(), plain.x_range());
  EXPECT_NEAR(equal.y_range().mean(), 5400005, 1e-6);
  for (const Eigen::Vector2d& xy : track.xy) {
    const Eigen::Vector2d p = equal.ToPixel(xy);
    EXPECT_TRUE(
        equal.area().contains(cv::Point(cvRound(p.x()), cvRound(p.y()))))
        << p.transpose();
  }
  // A 10 m x 10 m square is drawn square.
  const Eigen::Vector2d d =
      equal.ToPixel({500010, 5400010}) - equal.ToPixel({500000, 5400000});
  EXPECT_NEAR(d.x(), -d.y(), 1e-6);
}

TEST(Plot, LinesBreakAtNonFinitePoints) {
  PlotSeries line;
  line.style = PlotSeries::Style::kLine;
  line.color = kRed;
  line.line_width_px = 3;
  line.xy = {{0, 1}, {4, 1}, {kNaN, kNaN}, {6, 1}, {10, 1}, {10, kInf}};
  PlotOptions options;
  options.y_range = Eigen::Vector2d(0, 2);
  const PlotFrame frame({line}, options);
  const cv::Mat image = RenderPlot({line}, options);
  int count = 0;
  for (const double x : {1.0, 2.0, 3.9, 6.1, 8.0, 9.5}) {
    RedCentroid(image, frame.ToPixel({x, 1}), 2, &count);
    EXPECT_GT(count, 5) << x;
  }
  RedCentroid(image, frame.ToPixel({5, 1}), 2, &count);
  EXPECT_EQ(count, 0);
  RedCentroid(image, frame.ToPixel({10, 1.5}), 3, &count);
  EXPECT_EQ(count, 0);
}

bool IsBlue(const cv::Vec3b& bgr) {
  return bgr[0] > 200 && bgr[1] < 60 && bgr[2] < 60;
}

int CountDark(const cv::Mat& image, const cv::Rect& rect) {
  return CountPixels(image(rect & cv::Rect(0, 0, image.cols, image.rows)),
                     [](const cv::Vec3b& p) { return p[1] < 128; });
}

TEST(Plot, BarsAndTickLabels) {
  PlotSeries bars;
  bars.style = PlotSeries::Style::kBars;
  bars.color = kBlue;
  bars.label = "registered [%]";
  bars.xy = {{0, 10}, {1, 50}, {2, 100}, {3, 75}};
  EXPECT_DOUBLE_EQ(BarWidth(bars), 0.8);
  PlotSeries uneven = bars;
  uneven.xy = {{0, 1}, {0.5, 1}, {2, 1}, {2, 3}};
  EXPECT_DOUBLE_EQ(BarWidth(uneven), 0.4);
  uneven.xy = {{7, 1}};
  EXPECT_DOUBLE_EQ(BarWidth(uneven), 0.8);
  uneven.bar_width = 0.25;  // Side-by-side bars of several series.
  EXPECT_DOUBLE_EQ(BarWidth(uneven), 0.25);
  uneven.bar_width = -1;
  EXPECT_THROW(PlotFrame({uneven}, PlotOptions()), Error);

  PlotOptions options;
  options.x_tick_labels = {{0, "a"}, {1, "bb"}, {2, "ccc"}, {3, "dddd"}};
  const PlotFrame frame({bars}, options);
  EXPECT_LE(frame.y_range()[0], 0);  // bars start at zero
  EXPECT_NEAR(frame.x_range()[0], -0.4 - 0.05 * 3.8, 1e-12);
  const cv::Mat image = RenderPlot({bars}, options);
  const auto at = [&](double x, double y) {
    const Eigen::Vector2d p = frame.ToPixel({x, y});
    return image.at<cv::Vec3b>(cvRound(p.y()), cvRound(p.x()));
  };
  const int bottom = frame.area().y + frame.area().height;
  for (const Eigen::Vector2d& xy : bars.xy) {
    EXPECT_TRUE(IsBlue(at(xy.x(), 0.5 * xy.y()))) << xy.x();
    EXPECT_TRUE(IsBlue(at(xy.x() + 0.35, 0.05 * xy.y()))) << xy.x();
    EXPECT_FALSE(IsBlue(at(xy.x() + 0.45, 0.5 * xy.y()))) << xy.x();
    if (xy.y() < 100) {
      EXPECT_FALSE(IsBlue(at(xy.x(), 1.05 * xy.y()))) << xy.x();
    }
    // The label text is under its bar.
    const int x = cvRound(frame.ToPixel(xy).x());
    EXPECT_GT(CountDark(image, cv::Rect(x - 20, bottom + 8, 40, 16)), 5);
  }
  // No numeric tick label (e.g. "1.5") between the bars.
  const int mid = cvRound(frame.ToPixel({1.5, 0}).x());
  EXPECT_EQ(CountDark(image, cv::Rect(mid - 10, bottom + 8, 20, 16)), 0);
  // The legend box (top right) adds the bar sample.
  options.legend = false;
  const cv::Mat no_legend = RenderPlot({bars}, options);
  const cv::Rect top_right(frame.area().x + frame.area().width - 250,
                           frame.area().y, 250, 40);
  EXPECT_GT(CountPixels(image(top_right), IsBlue) -
                CountPixels(no_legend(top_right), IsBlue),
            50);
}

TEST(Plot, DegenerateInputsDoNotCrash) {
  PlotSeries one;
  one.xy = {{2, 3}};
  PlotSeries same;
  same.style = PlotSeries::Style::kLine;
  same.xy = {{1, 1}, {1, 1}, {1, 1}};
  PlotSeries bad;
  bad.style = PlotSeries::Style::kBars;
  bad.xy = {{kNaN, 1}, {kInf, 2}, {1, -kInf}, {1e308, 1e308}};
  PlotSeries huge;
  huge.style = PlotSeries::Style::kLine;
  huge.xy = {{-1e300, 1e300}, {1e300, -1e300}, {0, 0}};
  PlotSeries empty;
  empty.label = "empty";
  PlotOptions options;
  options.title = std::string(500, 'T');
  options.y_label = std::string(500, 'Y');
  const std::vector<std::vector<PlotSeries>> cases = {
      {}, {one}, {same}, {bad}, {huge}, {empty}, {one, same, bad, huge, empty}};
  for (const bool equal_axes : {false, true}) {
    for (const auto& series : cases) {
      options.equal_axes = equal_axes;
      const cv::Mat image = RenderPlot(series, options);
      EXPECT_EQ(image.size(), cv::Size(900, 700));
    }
  }
  // A lone point sits in the middle of the axes.
  const PlotFrame frame({one}, options);
  const Eigen::Vector2d p = frame.ToPixel({2, 3});
  EXPECT_NEAR(p.x(), frame.area().x + 0.5 * frame.area().width, 1e-6);
  EXPECT_NEAR(p.y(), frame.area().y + 0.5 * frame.area().height, 1e-6);
  // Points far outside explicit ranges, on the smallest image.
  options.width_px = 200;
  options.height_px = 150;
  options.x_range = Eigen::Vector2d(0, 1e-150);
  options.y_range = Eigen::Vector2d(-1, 1);
  EXPECT_EQ(RenderPlot({one, huge, bad}, options).size(), cv::Size(200, 150));
  // With a legend, which weighs where the data would be hidden.
  huge.label = "huge";
  EXPECT_EQ(RenderPlot({one, huge, bad}, options).size(), cv::Size(200, 150));
}

TEST(Plot, BadOptionsAreRejected) {
  PlotOptions options;
  EXPECT_NO_THROW(options.Check());
  options.width_px = 10;
  EXPECT_THROW(options.Check(), Error);
  options = PlotOptions();
  options.x_range = Eigen::Vector2d(1, 1);
  EXPECT_THROW(options.Check(), Error);
  options.x_range = Eigen::Vector2d(0, kNaN);
  EXPECT_THROW(RenderPlot({}, options), Error);
  options = PlotOptions();
  options.x_tick_labels = {{kInf, "x"}};
  EXPECT_THROW(options.Check(), Error);
  PlotSeries series;
  series.marker_size_px = -1;
  EXPECT_THROW(RenderPlot({series}, PlotOptions()), Error);
  series.marker_size_px = 5;
  series.line_width_px = kNaN;
  EXPECT_THROW(RenderPlot({series}, PlotOptions()), Error);
}

// A rising curve with its last point in the top-right corner, like a
// runtime-scaling plot: the legend moves to a corner without data, so every
// marker stays visible.
TEST(Plot, LegendAvoidsTheData) {
  PlotSeries rising, flat;
  rising.label = "exhaustive";
  rising.color = kRed;
  rising.marker_size_px = 9;
  rising.xy = {{50, 300}, {100, 900}, {200, 3000}, {400, 11500}};
  flat.label = "a longer legend label";
  flat.color = kBlue;
  flat.style = PlotSeries::Style::kLine;
  flat.xy = {{50, 20}, {400, 140}};
  PlotOptions options;
  const PlotFrame frame({rising, flat}, options);
  const cv::Mat image = RenderPlot({rising, flat}, options);
  for (const Eigen::Vector2d& xy : rising.xy) {
    int count = 0;
    RedCentroid(image, frame.ToPixel(xy), 6, &count);
    EXPECT_GT(count, 30) << "marker hidden at " << xy.transpose();
  }
  // The legend (its red sample marker) sits in the top-left corner.
  const cv::Rect& area = frame.area();
  const cv::Rect top_left(area.x, area.y, area.width / 2, area.height / 4);
  EXPECT_GT(CountPixels(image(top_left), IsRed), 10);
  // With no data in the way, it stays top right.
  PlotSeries low = flat;
  low.xy = {{0, 0}, {10, 0.1}};
  PlotOptions fixed;
  fixed.y_range = Eigen::Vector2d(0, 10);
  const PlotFrame low_frame({low}, fixed);
  const cv::Mat low_image = RenderPlot({low}, fixed);
  const cv::Rect& low_area = low_frame.area();
  const cv::Rect top_right(low_area.x + low_area.width / 2, low_area.y,
                           low_area.width / 2, low_area.height / 4);
  const auto is_blue = [](const cv::Vec3b& bgr) {
    return bgr[0] > 150 && bgr[1] < 120 && bgr[2] < 120;
  };
  EXPECT_GT(CountPixels(low_image(top_right), is_blue), 10);
}

TEST(Plot, WritesPngAtTheRequestedSize) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "plot.png");
  PlotSeries series;
  series.label = "track";
  series.style = PlotSeries::Style::kLine;
  series.color = PlotColor(0);
  series.xy = {{0, 0}, {1, 2}, {2, 1}};
  PlotOptions options;
  options.width_px = 640;
  options.height_px = 480;
  options.title = "PNG";
  WritePlotPng(path, {series}, options);
  EXPECT_FALSE(ExistsFile(path + ".tmp"));
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, 640);
  EXPECT_EQ(back.rows, 480);
  EXPECT_EQ(cv::norm(back, RenderPlot({series}, options), cv::NORM_INF), 0);

  const std::string bad_path = JoinPaths(dir, "missing/plot.png");
  try {
    WritePlotPng(bad_path, {series}, options);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(bad_path), std::string::npos);
  }
  options.height_px = 0;
  try {
    WritePlotPng(path, {series}, options);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": PlotOptions.height_px"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace dcslam
