// Drawing. Ticks and the data-to-pixel mapping are in plot_frame.cc.
#include "exporters/plot/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"

namespace dcslam {
namespace {

const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kText(30, 30, 30);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kLegendBorder(160, 160, 160);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.45;
constexpr double kLabelScale = 0.55;
constexpr int kShift = 4;  // sub-pixel bits, so markers sit at exact spots

using Vec2 = Eigen::Vector2d;

// Only for coordinates already clipped to near the image.
cv::Point ToFixed(const Vec2& p) {
  return cv::Point(cvRound(p.x() * (1 << kShift)),
                   cvRound(p.y() * (1 << kShift)));
}

// Draws text so that `anchor` is at fraction (ax, ay) of its box: (0.5, 0)
// centres it with its top at the anchor, (1, 0.5) right-aligns it.
void DrawText(cv::Mat* image, const std::string& text, cv::Point anchor,
              double ax, double ay, double scale) {
  if (text.empty()) return;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  const cv::Point origin(anchor.x - cvRound(ax * size.width),
                         anchor.y + cvRound((1 - ay) * size.height));
  cv::putText(*image, text, origin, kFont, scale, kText, 1, cv::LINE_AA);
}

// OpenCV has no rotated text: draw on a strip and rotate it.
void DrawVerticalText(cv::Mat* image, const std::string& text, cv::Point center,
                      double scale) {
  if (text.empty()) return;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat strip(size.height + baseline + 4, size.width + 4, CV_8UC3, kWhite);
  cv::putText(strip, text, cv::Point(2, size.height + 2), kFont, scale, kText,
              1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect target(center.x - rotated.cols / 2,
                        center.y - rotated.rows / 2, rotated.cols,
                        rotated.rows);
  const cv::Rect visible = target & cv::Rect(0, 0, image->cols, image->rows);
  if (visible.empty()) return;
  rotated(visible - target.tl()).copyTo((*image)(visible));
}

struct Tick {
  double value;
  std::string label;
};

std::string FormatTick(double value, double step) {
  if (std::abs(value) < 1e-9 * step) value = 0;  // no "-0"
  const int decimals =
      std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-6)));
  char buffer[64];
  if (step >= 1e-6 && std::abs(value) < 1e15) {
    std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  }
  return buffer;
}

std::vector<Tick> NumericTicks(const Vec2& range, int max_ticks) {
  const std::vector<double> values =
      NiceTicks(range[0], range[1], std::max(2, max_ticks));
  const double step = values.size() > 1 ? values[1] - values[0] : 1.0;
  std::vector<Tick> ticks;
  for (const double v : values) ticks.push_back({v, FormatTick(v, step)});
  return ticks;
}

std::vector<Tick> XTicks(const PlotFrame& frame, const PlotOptions& options) {
  if (options.x_tick_labels.empty()) {
    return NumericTicks(frame.x_range(), frame.area().width / 90);
  }
  std::vector<Tick> ticks;
  for (const auto& [x, label] : options.x_tick_labels) {
    if (x >= frame.x_range()[0] && x <= frame.x_range()[1]) {
      ticks.push_back({x, label});
    }
  }
  return ticks;
}

// Shrinks the x tick labels until neighbours do not overlap (to a limit).
double XTickScale(const PlotFrame& frame, std::vector<Tick> ticks) {
  std::sort(ticks.begin(), ticks.end(),
            [](const Tick& a, const Tick& b) { return a.value < b.value; });
  double spacing = frame.area().width;
  int widest = 0;
  for (size_t i = 0; i < ticks.size(); ++i) {
    int baseline = 0;
    widest = std::max(
        widest,
        cv::getTextSize(ticks[i].label, kFont, kTickScale, 1, &baseline).width);
    if (i > 0) {
      spacing = std::min(
          spacing, (ticks[i].value - ticks[i - 1].value) * frame.x_scale());
    }
  }
  if (widest <= 0.9 * spacing) return kTickScale;
  return std::max(0.3, kTickScale * 0.9 * spacing / widest);
}

int XPixel(const PlotFrame& frame, double x) {
  return cvRound(frame.ToPixel(Vec2(x, frame.y_range()[0])).x());
}
int YPixel(const PlotFrame& frame, double y) {
  return cvRound(frame.ToPixel(Vec2(frame.x_range()[0], y)).y());
}

void DrawGrid(cv::Mat* image, const PlotFrame& frame,
              const std::vector<Tick>& x_ticks,
              const std::vector<Tick>& y_ticks) {
  const cv::Rect& a = frame.area();
  for (const Tick& t : x_ticks) {
    const int x = XPixel(frame, t.value);
    cv::line(*image, {x, a.y}, {x, a.y + a.height}, kGrid, 1);
  }
  for (const Tick& t : y_ticks) {
    const int y = YPixel(frame, t.value);
    cv::line(*image, {a.x, y}, {a.x + a.width, y}, kGrid, 1);
  }
}

void DrawTickLabels(cv::Mat* image, const PlotFrame& frame,
                    const std::vector<Tick>& x_ticks,
                    const std::vector<Tick>& y_ticks) {
  const cv::Rect& a = frame.area();
  const int bottom = a.y + a.height;
  const double x_scale = XTickScale(frame, x_ticks);
  for (const Tick& t : x_ticks) {
    const int x = XPixel(frame, t.value);
    cv::line(*image, {x, bottom}, {x, bottom + 5}, kBlack, 1);
    DrawText(image, t.label, {x, bottom + 9}, 0.5, 0, x_scale);
  }
  for (const Tick& t : y_ticks) {
    const int y = YPixel(frame, t.value);
    cv::line(*image, {a.x - 5, y}, {a.x, y}, kBlack, 1);
    DrawText(image, t.label, {a.x - 8, y}, 1, 0.5, kTickScale);
  }
}

// Clips the segment a-b to the box [lo, hi] (Liang-Barsky); false if it
// misses the box.
bool ClipSegment(const Vec2& lo, const Vec2& hi, Vec2* a, Vec2* b) {
  const Vec2 d = *b - *a;
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 2; ++k) {
    const double p[2] = {-d[k], d[k]};
    const double q[2] = {(*a)[k] - lo[k], hi[k] - (*a)[k]};
    for (int side = 0; side < 2; ++side) {
      if (p[side] == 0) {
        if (q[side] < 0) return false;
        continue;
      }
      const double t = q[side] / p[side];
      if (p[side] < 0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
    }
  }
  if (!(t0 <= t1)) return false;
  const Vec2 start = *a + t0 * d;
  *b = *a + t1 * d;
  *a = start;
  return a->allFinite() && b->allFinite();
}

// Draws one series on `plot`, the axes area of the image, so OpenCV clips
// to it; coordinates are first clipped to a slightly larger box so that far
// away points never reach integer conversion.
void DrawSeries(cv::Mat* plot, const PlotFrame& frame, const PlotSeries& s) {
  const Vec2 origin(frame.area().x, frame.area().y);
  const double pad = 2 + std::max(s.marker_size_px, s.line_width_px);
  const Vec2 lo(-pad, -pad), hi(plot->cols + pad, plot->rows + pad);
  const auto inside = [&](const Vec2& p) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  };
  // Returns Vec2, not an Eigen expression holding a dead temporary.
  const auto pixel = [&](const Vec2& xy) -> Vec2 {
    return frame.ToPixel(xy) - origin;
  };
  const int thickness = std::max(1, cvRound(s.line_width_px));
  const double half_width = 0.5 * BarWidth(s);
  bool has_previous = false;
  Vec2 previous = Vec2::Zero();
  for (const Vec2& xy : s.xy) {
    const Vec2 p = pixel(xy);
    const bool usable =
        xy.allFinite() && xy.cwiseAbs().maxCoeff() <= 1e300 && p.allFinite();
    if (s.style == PlotSeries::Style::kLine) {
      Vec2 a = previous, b = p;
      if (usable && has_previous && ClipSegment(lo, hi, &a, &b)) {
        cv::line(*plot, ToFixed(a), ToFixed(b), s.color, thickness, cv::LINE_AA,
                 kShift);
      }
      has_previous = usable;  // a skipped point breaks the line
      previous = p;
    } else if (s.style == PlotSeries::Style::kPoints) {
      const int radius = cvRound(0.5 * s.marker_size_px * (1 << kShift));
      if (usable && inside(p) && radius > 0) {
        cv::circle(*plot, ToFixed(p), radius, s.color, cv::FILLED, cv::LINE_AA,
                   kShift);
      }
    } else if (usable) {
      Vec2 c0 = pixel(Vec2(xy.x() - half_width, 0));
      Vec2 c1 = pixel(Vec2(xy.x() + half_width, xy.y()));
      if (!c0.allFinite() || !c1.allFinite()) continue;
      c0 = c0.cwiseMax(lo).cwiseMin(hi);
      c1 = c1.cwiseMax(lo).cwiseMin(hi);
      const cv::Point p0(cvRound(c0.x()), cvRound(c0.y()));
      const cv::Point p1(cvRound(c1.x()), cvRound(c1.y()));
      cv::rectangle(*plot, p0, p1, s.color, cv::FILLED);
      cv::rectangle(*plot, p0, p1, 0.6 * s.color, 1);
    }
  }
}

void DrawLegendSample(cv::Mat* image, const PlotSeries& s, cv::Point center) {
  switch (s.style) {
    case PlotSeries::Style::kPoints:
      cv::circle(*image, center,
                 std::clamp(cvRound(0.5 * s.marker_size_px), 2, 8), s.color,
                 cv::FILLED, cv::LINE_AA);
      break;
    case PlotSeries::Style::kLine:
      cv::line(*image, center - cv::Point(12, 0), center + cv::Point(12, 0),
               s.color, std::clamp(cvRound(s.line_width_px), 1, 6),
               cv::LINE_AA);
      break;
    case PlotSeries::Style::kBars:
      cv::rectangle(*image, center - cv::Point(7, 5), center + cv::Point(7, 5),
                    s.color, cv::FILLED);
      break;
  }
}

// How much of the data a legend box at `box` (image pixels) would hide:
// markers and bars inside it, and line samples every few pixels.
int CoveredData(const PlotFrame& frame, const std::vector<PlotSeries>& series,
                const cv::Rect& box) {
  const auto covers = [&](const Vec2& p) {
    return p.allFinite() && p.x() >= box.x - 4 && p.x() <= box.br().x + 4 &&
           p.y() >= box.y - 4 && p.y() <= box.br().y + 4;
  };
  int covered = 0;
  for (const PlotSeries& s : series) {
    const double half_width =
        s.style == PlotSeries::Style::kBars ? 0.5 * BarWidth(s) : 0;
    for (size_t i = 0; i < s.xy.size(); ++i) {
      if (!s.xy[i].allFinite()) continue;
      const Vec2 p = frame.ToPixel(s.xy[i]);
      if (s.style == PlotSeries::Style::kBars) {
        const Vec2 c0 = frame.ToPixel(Vec2(s.xy[i].x() - half_width, 0));
        const Vec2 c1 =
            frame.ToPixel(Vec2(s.xy[i].x() + half_width, s.xy[i].y()));
        if (!c0.allFinite() || !c1.allFinite()) continue;
        const Vec2 lo = c0.cwiseMin(c1), hi = c0.cwiseMax(c1);
        covered += lo.x() <= box.br().x && hi.x() >= box.x &&
                   lo.y() <= box.br().y && hi.y() >= box.y;
        continue;
      }
      covered += covers(p);
      if (s.style != PlotSeries::Style::kLine || i == 0 ||
          !s.xy[i - 1].allFinite()) {
        continue;
      }
      const Vec2 q = frame.ToPixel(s.xy[i - 1]);
      if (!q.allFinite()) continue;
      // Clamped before the cast: far-off points give huge distances.
      const int steps = static_cast<int>(std::min(200.0, (p - q).norm() / 6.0));
      for (int k = 1; k < steps; ++k)
        covered += covers(q + (p - q) * k / steps);
    }
  }
  return covered;
}

// Inside the axes, in the corner that hides the least data (top right on a
// tie); entries that do not fit the axes are left out.
void DrawLegend(cv::Mat* image, const PlotFrame& frame,
                const std::vector<PlotSeries>& series) {
  constexpr int kRow = 20, kSample = 28, kPad = 8, kMargin = 10;
  const cv::Rect& area = frame.area();
  std::vector<const PlotSeries*> entries;
  int text_width = 0;
  for (const PlotSeries& s : series) {
    if (s.label.empty() ||
        static_cast<int>(entries.size() + 1) * kRow + 30 > area.height) {
      continue;
    }
    entries.push_back(&s);
    int baseline = 0;
    text_width = std::max(
        text_width,
        cv::getTextSize(s.label, kFont, kTickScale, 1, &baseline).width);
  }
  if (entries.empty()) return;
  const int width = kPad + kSample + kPad + text_width + kPad;
  const int height = static_cast<int>(entries.size()) * kRow + 2 * kPad;
  const int left = area.x + kMargin, right = area.br().x - width - kMargin;
  const int top = area.y + kMargin, bottom = area.br().y - height - kMargin;
  cv::Rect box(right, top, width, height);
  int least = CoveredData(frame, series, box);
  for (const cv::Point corner : {cv::Point(left, top), cv::Point(right, bottom),
                                 cv::Point(left, bottom)}) {
    if (least == 0) break;
    const cv::Rect candidate(corner.x, corner.y, width, height);
    const int covered = CoveredData(frame, series, candidate);
    if (covered < least) {
      least = covered;
      box = candidate;
    }
  }
  cv::rectangle(*image, box, kWhite, cv::FILLED);
  cv::rectangle(*image, box, kLegendBorder, 1);
  for (size_t i = 0; i < entries.size(); ++i) {
    const int y = box.y + kPad + static_cast<int>(i) * kRow + kRow / 2;
    DrawLegendSample(image, *entries[i], {box.x + kPad + kSample / 2, y});
    DrawText(image, entries[i]->label, {box.x + 2 * kPad + kSample, y}, 0, 0.5,
             kTickScale);
  }
}

}  // namespace

cv::Mat RenderPlot(const std::vector<PlotSeries>& series,
                   const PlotOptions& options) {
  const PlotFrame frame(series, options);
  const cv::Rect& area = frame.area();
  cv::Mat image(options.height_px, options.width_px, CV_8UC3, kWhite);
  const std::vector<Tick> x_ticks = XTicks(frame, options);
  const std::vector<Tick> y_ticks =
      NumericTicks(frame.y_range(), area.height / 55);
  DrawGrid(&image, frame, x_ticks, y_ticks);
  cv::Mat plot = image(area);  // a view into image
  for (const PlotSeries& s : series) DrawSeries(&plot, frame, s);
  cv::rectangle(image, area.tl(), area.br(), kBlack, 1);
  DrawTickLabels(&image, frame, x_ticks, y_ticks);
  if (options.legend) DrawLegend(&image, frame, series);
  DrawText(&image, options.title, {options.width_px / 2, 14}, 0.5, 0, 0.7);
  DrawText(&image, options.x_label,
           {area.x + area.width / 2, area.y + area.height + 34}, 0.5, 0,
           kLabelScale);
  DrawVerticalText(&image, options.y_label, {16, area.y + area.height / 2},
                   kLabelScale);
  return image;
}

void WritePlotPng(const std::string& path,
                  const std::vector<PlotSeries>& series,
                  const PlotOptions& options) {
  cv::Mat image;
  try {
    image = RenderPlot(series, options);
  } catch (const Error& e) {
    DCSLAM_THROW(path << ": " << e.what());
  }
  std::vector<uchar> png;
  bool ok = false;
  try {
    ok = cv::imencode(".png", image, png);
  } catch (const cv::Exception& e) {
    DCSLAM_THROW(path << ": cannot encode PNG (" << e.what() << ")");
  }
  DCSLAM_CHECK(ok, path << ": cannot encode PNG");
  WriteFileAtomic(path, std::string(png.begin(), png.end()));
}

}  // namespace dcslam
