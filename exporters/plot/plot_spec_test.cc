#include "exporters/plot/plot_spec.h"

#include <gtest/gtest.h>

#include <cmath>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

PlotSpec Parse(const std::string& text) {
  return ParsePlotSpec(Json::Parse(text), "spec.json");
}

// The error message of parsing `text`, or "" if it parsed.
std::string ParseError(const std::string& text) {
  try {
    Parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void ExpectScalar(const cv::Scalar& actual, const cv::Scalar& expected) {
  for (int c = 0; c < 4; ++c) EXPECT_EQ(actual[c], expected[c]) << "c" << c;
}

const char kFullSpec[] = R"({
  "title": "Registered", "x_label": "dataset", "y_label": "images [%]",
  "width": 640, "height": 480.0, "equal_axes": true, "legend": false,
  "x_range": [-0.5, 1.5], "y_range": [0, 100],
  "x_tick_labels": [[0, "lawn 1"], [1, "marsh 1"]],
  "output": "figs/registered.png",
  "series": [
    {"label": "COLMAP", "style": "bars", "color": [10, 20, 30],
     "xy": [[0, 93.5], [1, 71]]},
    {"label": "DC-SLAM", "style": "line", "color": 5, "line_width": 3.5,
     "xy": [[0, 98], [1, 90.25]]},
    {"style": "points", "marker_size": 8, "xy": [[0.5, -2e3]]}
  ]
})";

TEST(PlotSpec, FullSpec) {
  const PlotSpec spec = Parse(kFullSpec);
  const PlotOptions& o = spec.options;
  EXPECT_EQ(o.title, "Registered");
  EXPECT_EQ(o.x_label, "dataset");
  EXPECT_EQ(o.y_label, "images [%]");
  EXPECT_EQ(o.width_px, 640);
  EXPECT_EQ(o.height_px, 480);
  EXPECT_TRUE(o.equal_axes);
  EXPECT_FALSE(o.legend);
  ASSERT_TRUE(o.x_range && o.y_range);
  EXPECT_EQ(*o.x_range, Eigen::Vector2d(-0.5, 1.5));
  EXPECT_EQ(*o.y_range, Eigen::Vector2d(0, 100));
  ASSERT_EQ(o.x_tick_labels.size(), 2u);
  EXPECT_EQ(o.x_tick_labels[0], std::make_pair(0.0, std::string("lawn 1")));
  EXPECT_EQ(o.x_tick_labels[1], std::make_pair(1.0, std::string("marsh 1")));
  EXPECT_EQ(spec.output_path, "figs/registered.png");

  ASSERT_EQ(spec.series.size(), 3u);
  const PlotSeries& bars = spec.series[0];
  EXPECT_EQ(bars.label, "COLMAP");
  EXPECT_EQ(bars.style, PlotSeries::Style::kBars);
  ExpectScalar(bars.color, cv::Scalar(10, 20, 30));
  ASSERT_EQ(bars.xy.size(), 2u);
  EXPECT_EQ(bars.xy[0], Eigen::Vector2d(0, 93.5));
  EXPECT_EQ(bars.xy[1], Eigen::Vector2d(1, 71));
  const PlotSeries& line = spec.series[1];
  EXPECT_EQ(line.style, PlotSeries::Style::kLine);
  ExpectScalar(line.color, PlotColor(5));
  EXPECT_DOUBLE_EQ(line.line_width_px, 3.5);
  EXPECT_EQ(line.xy[1], Eigen::Vector2d(1, 90.25));
  const PlotSeries& points = spec.series[2];
  EXPECT_EQ(points.label, "");
  EXPECT_EQ(points.style, PlotSeries::Style::kPoints);
  ExpectScalar(points.color, PlotColor(2));
  EXPECT_DOUBLE_EQ(points.marker_size_px, 8);
  ASSERT_EQ(points.xy.size(), 1u);
  EXPECT_EQ(points.xy[0], Eigen::Vector2d(0.5, -2000));
}

TEST(PlotSpec, Defaults) {
  const PlotSpec spec =
      Parse(R"({"series": [{"xy": []}, {"xy": [[1, 2]]}, {"xy": []}]})");
  const PlotOptions defaults;
  const PlotOptions& o = spec.options;
  EXPECT_EQ(o.title, "");
  EXPECT_EQ(o.x_label, "");
  EXPECT_EQ(o.y_label, "");
  EXPECT_EQ(o.width_px, defaults.width_px);
  EXPECT_EQ(o.height_px, defaults.height_px);
  EXPECT_EQ(o.equal_axes, defaults.equal_axes);
  EXPECT_EQ(o.legend, defaults.legend);
  EXPECT_FALSE(o.x_range.has_value());
  EXPECT_FALSE(o.y_range.has_value());
  EXPECT_TRUE(o.x_tick_labels.empty());
  EXPECT_EQ(spec.output_path, "");
  ASSERT_EQ(spec.series.size(), 3u);
  const PlotSeries plain;
  for (int i = 0; i < 3; ++i) {
    const PlotSeries& s = spec.series[i];
    EXPECT_EQ(s.label, "");
    EXPECT_EQ(s.style, PlotSeries::Style::kPoints);
    ExpectScalar(s.color, PlotColor(i));
    EXPECT_EQ(s.marker_size_px, plain.marker_size_px);
    EXPECT_EQ(s.line_width_px, plain.line_width_px);
  }
  EXPECT_TRUE(spec.series[0].xy.empty());
  ASSERT_EQ(spec.series[1].xy.size(), 1u);
  EXPECT_EQ(spec.series[1].xy[0], Eigen::Vector2d(1, 2));
  // Palette colours differ, so the default really is per index.
  EXPECT_NE(spec.series[0].color, spec.series[1].color);
  EXPECT_TRUE(Parse(R"({"series": []})").series.empty());
}

TEST(PlotSpec, NullYBecomesNaN) {
  const PlotSpec spec = Parse(
      R"({"series": [{"style": "line", "xy": [[0, 1], [1, null], [2, 3]]}]})");
  const std::vector<Eigen::Vector2d>& xy = spec.series[0].xy;
  ASSERT_EQ(xy.size(), 3u);
  EXPECT_EQ(xy[0], Eigen::Vector2d(0, 1));
  EXPECT_EQ(xy[1].x(), 1);
  EXPECT_TRUE(std::isnan(xy[1].y()));
  EXPECT_EQ(xy[2], Eigen::Vector2d(2, 3));
  // Only y may be null.
  EXPECT_EQ(ParseError(R"({"series": [{"xy": [[null, 1]]}]})"),
            "spec.json: series[0].xy[0][0]: expected a number, got null");
}

TEST(PlotSpec, StructureErrors) {
  EXPECT_EQ(ParseError("[1, 2]"),
            "spec.json: expected an object at the top level, got an array of "
            "2");
  EXPECT_EQ(ParseError(R"({"title": "t"})"), "spec.json: missing key 'series'");
  EXPECT_EQ(ParseError(R"({"series": {}})"),
            "spec.json: series: expected an array, got an object");
  EXPECT_EQ(ParseError(R"({"series": [{"xy": []}, 3]})"),
            "spec.json: series[1]: expected an object, got the number 3");
  EXPECT_EQ(ParseError(R"({"series": [{"label": "a"}]})"),
            "spec.json: series[0]: missing key 'xy'");
}

TEST(PlotSpec, UnknownKeys) {
  const std::string top = ParseError(R"({"titel": "x", "series": []})");
  EXPECT_EQ(
      top.rfind("spec.json: unknown key 'titel' (expected one of title,", 0),
      0u)
      << top;
  EXPECT_NE(top.find("series)"), std::string::npos) << top;
  const std::string series =
      ParseError(R"({"series": [{"xy": []}, {"xy": [], "colour": 1}]})");
  EXPECT_EQ(series.rfind("spec.json: series[1]: unknown key 'colour'", 0), 0u)
      << series;
}

TEST(PlotSpec, WrongTypes) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"("title": 3)", "title: expected a string, got the number 3"},
      {R"("y_label": null)", "y_label: expected a string, got null"},
      {R"("width": "900")", "width: expected a number, got a string"},
      {R"("width": 900.5)", "width: expected an integer, got the number 900.5"},
      {R"("height": 1e20)", "height: integer out of range"},
      {R"("legend": 1)", "legend: expected true or false, got the number 1"},
      {R"("equal_axes": "no")",
       "equal_axes: expected true or false, got a "
       "string"},
      {R"("x_range": [1])", "x_range: expected [min, max], got an array of 1"},
      {R"("y_range": [0, "5"])", "y_range[1]: expected a number, got a string"},
      {R"("x_range": [0, 1e999])", "x_range[1]: number too large for a double"},
      {R"("x_tick_labels": [[0, "a"], [1]])",
       "x_tick_labels[1]: expected [x, \"label\"], got an array of 1"},
      {R"("x_tick_labels": [["a", "b"]])",
       "x_tick_labels[0][0]: expected a number, got a string"},
      {R"("x_tick_labels": [[0, 1]])",
       "x_tick_labels[0][1]: expected a string, got the number 1"},
      {R"("output": false)", "output: expected a string, got a bool"},
  };
  for (const auto& [entry, message] : cases) {
    EXPECT_EQ(ParseError("{" + entry + R"(, "series": []})"),
              "spec.json: " + message);
  }
}

// `series` is the JSON of series[0]; its errors start with "series[0]".
std::string SeriesError(const std::string& series) {
  return ParseError(R"({"series": [)" + series + "]}");
}

TEST(PlotSpec, SeriesErrors) {
  EXPECT_EQ(SeriesError(R"({"xy": [], "style": "dots"})"),
            "spec.json: series[0].style: unknown style 'dots' (expected "
            "points, line or bars)");
  EXPECT_EQ(SeriesError(R"({"xy": [], "style": 1})"),
            "spec.json: series[0].style: expected a string, got the number 1");
  EXPECT_EQ(SeriesError(R"({"xy": [], "label": ["a"]})"),
            "spec.json: series[0].label: expected a string, got an array of 1");
  EXPECT_EQ(SeriesError(R"({"xy": {"x": 1}})"),
            "spec.json: series[0].xy: expected an array, got an object");
  EXPECT_EQ(SeriesError(R"({"xy": [[0, 1], [1, 2, 3]]})"),
            "spec.json: series[0].xy[1]: expected [x, y], got an array of 3");
  EXPECT_EQ(SeriesError(R"({"xy": [[0, 1], 5]})"),
            "spec.json: series[0].xy[1]: expected [x, y], got the number 5");
  EXPECT_EQ(SeriesError(R"({"xy": [[0, 1], [2, "3"]]})"),
            "spec.json: series[0].xy[1][1]: expected a number, got a string");
  EXPECT_EQ(SeriesError(R"({"xy": [[true, 1]]})"),
            "spec.json: series[0].xy[0][0]: expected a number, got a bool");
  EXPECT_EQ(SeriesError(R"({"xy": [[1e400, 1]]})"),
            "spec.json: series[0].xy[0][0]: number too large for a double");
  EXPECT_EQ(SeriesError(R"({"xy": [], "marker_size": "big"})"),
            "spec.json: series[0].marker_size: expected a number, got a "
            "string");
  // The error names the failing series, not just the first one.
  EXPECT_EQ(ParseError(R"({"series": [{"xy": []}, {"xy": [[0]]}]})"),
            "spec.json: series[1].xy[0]: expected [x, y], got an array of 1");
}

TEST(PlotSpec, ColorErrors) {
  EXPECT_EQ(SeriesError(R"({"xy": [], "color": [0, 256, 0]})"),
            "spec.json: series[0].color[1]: expected 0-255, got 256");
  EXPECT_EQ(SeriesError(R"({"xy": [], "color": [-1, 0, 0]})"),
            "spec.json: series[0].color[0]: expected 0-255, got -1");
  EXPECT_EQ(SeriesError(R"({"xy": [], "color": [0, 0]})"),
            "spec.json: series[0].color: expected [b, g, r] or a palette "
            "index, got an array of 2");
  EXPECT_EQ(SeriesError(R"({"xy": [], "color": "red"})"),
            "spec.json: series[0].color: expected [b, g, r] or a palette "
            "index, got a string");
  EXPECT_EQ(SeriesError(R"({"xy": [], "color": [0, 0.5, 0]})"),
            "spec.json: series[0].color[1]: expected an integer, got the "
            "number 0.5");
  EXPECT_EQ(SeriesError(R"({"xy": [], "color": -2})"),
            "spec.json: series[0].color: palette index must be >= 0");
  // Bounds are inclusive.
  ExpectScalar(Parse(R"({"series": [{"xy": [], "color": [0, 255, 0]}]})")
                   .series[0]
                   .color,
               cv::Scalar(0, 255, 0));
}

TEST(PlotSpec, ValueChecksNameTheSource) {
  EXPECT_EQ(ParseError(R"({"width": 50, "series": []})"),
            "spec.json: PlotOptions.width_px must be in [200, 20000], got 50");
  const std::string range = ParseError(R"({"x_range": [2, 1], "series": []})");
  EXPECT_EQ(range.rfind("spec.json: PlotOptions.x_range must be finite", 0), 0u)
      << range;
  const std::string marker =
      ParseError(R"({"series": [{"xy": []}, {"xy": [], "marker_size": -1}]})");
  EXPECT_EQ(marker.rfind("spec.json: series[1]: ", 0), 0u) << marker;
  EXPECT_NE(marker.find("marker_size_px must be in [0, 1000], got -1"),
            std::string::npos)
      << marker;
  const std::string width =
      ParseError(R"({"series": [{"xy": [], "line_width": 0}]})");
  EXPECT_EQ(width.rfind("spec.json: series[0]: ", 0), 0u) << width;
  EXPECT_NE(width.find("line_width_px"), std::string::npos) << width;
}

TEST(PlotSpec, RendersParsedSpec) {
  const PlotSpec spec = Parse(R"({
    "width": 400, "height": 300, "x_range": [0, 10], "y_range": [0, 10],
    "legend": false,
    "series": [{"color": [0, 0, 255], "marker_size": 11, "xy": [[5, 5]]},
               {"style": "line", "color": [255, 0, 0], "line_width": 3,
                "xy": [[1, 2], [9, 2], [9, null]]}]
  })");
  const cv::Mat image = RenderPlot(spec.series, spec.options);
  ASSERT_EQ(image.cols, 400);
  ASSERT_EQ(image.rows, 300);
  ASSERT_EQ(image.type(), CV_8UC3);
  const PlotFrame frame(spec.series, spec.options);
  const auto pixel = [&](double x, double y) {
    const Eigen::Vector2d p = frame.ToPixel({x, y});
    return image.at<cv::Vec3b>(cvRound(p.y()), cvRound(p.x()));
  };
  EXPECT_EQ(pixel(5, 5), cv::Vec3b(0, 0, 255));          // red marker
  EXPECT_EQ(pixel(5, 2), cv::Vec3b(255, 0, 0));          // blue line
  EXPECT_EQ(pixel(5.3, 7.3), cv::Vec3b(255, 255, 255));  // off the grid
}

TEST(PlotSpec, FileRoundTrip) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "figure.json");
  WriteFileAtomic(path, kFullSpec);
  const PlotSpec from_file = ReadPlotSpecFile(path);
  const PlotSpec direct = Parse(kFullSpec);
  EXPECT_EQ(from_file.output_path, "figs/registered.png");
  EXPECT_EQ(from_file.options.title, direct.options.title);
  EXPECT_EQ(from_file.options.width_px, 640);
  ASSERT_EQ(from_file.series.size(), direct.series.size());
  for (size_t i = 0; i < direct.series.size(); ++i) {
    EXPECT_EQ(from_file.series[i].xy, direct.series[i].xy) << i;
    EXPECT_EQ(from_file.series[i].label, direct.series[i].label) << i;
  }
}

TEST(PlotSpec, FileErrorsNameThePath) {
  const std::string dir = CreateTestDir();
  const auto error = [](const std::string& path) -> std::string {
    try {
      ReadPlotSpecFile(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  const std::string missing = JoinPaths(dir, "missing.json");
  EXPECT_NE(error(missing).find(missing), std::string::npos) << error(missing);
  const std::string syntax = JoinPaths(dir, "syntax.json");
  WriteFileAtomic(syntax, "{\n  \"series\": [\n}");
  EXPECT_EQ(error(syntax).rfind(syntax + ": JSON parse error at line 3", 0), 0u)
      << error(syntax);
  const std::string bad = JoinPaths(dir, "bad.json");
  WriteFileAtomic(bad, R"({"series": [{"xy": [[0, "a"]]}]})");
  EXPECT_EQ(error(bad), bad +
                            ": series[0].xy[0][1]: expected a number, got "
                            "a string");
}

}  // namespace
}  // namespace dcslam
