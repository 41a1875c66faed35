#include "exporters/plot/plot_spec.h"

#include <cmath>
#include <limits>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"

namespace dcslam {
namespace {

// What a JSON value is, for "expected ..., got ..." messages.
std::string Describe(const Json& j) {
  switch (j.type()) {
    case Json::Type::kNull:
      return "null";
    case Json::Type::kBool:
      return "a bool";
    case Json::Type::kInt:
    case Json::Type::kDouble:
      return "the number " + j.Dump(0);
    case Json::Type::kString:
      return "a string";
    case Json::Type::kArray:  // the length is often the problem
      return "an array of " + std::to_string(j.size());
    case Json::Type::kObject:
      return "an object";
  }
  return "an unknown value";
}

std::string Key(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// Converts JSON values, prefixing every error with the source and the path.
class SpecReader {
 public:
  explicit SpecReader(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& path,
                         const std::string& what) const {
    DCSLAM_THROW(source_ << ": " << (path.empty() ? "" : path + ": ") << what);
  }

  [[noreturn]] void Expected(const std::string& path, const char* expected,
                             const Json& got) const {
    Fail(path, std::string("expected ") + expected + ", got " + Describe(got));
  }

  void CheckKeys(const Json& object, const std::string& path,
                 const std::vector<std::string>& allowed) const {
    if (object.type() != Json::Type::kObject) {
      Expected(path, "an object", object);
    }
    for (const auto& kv : object.items()) {
      bool known = false;
      for (const std::string& key : allowed) known = known || key == kv.first;
      if (known) continue;
      std::string list;
      for (const std::string& key : allowed) {
        list += (list.empty() ? "" : ", ") + key;
      }
      Fail(path,
           "unknown key '" + kv.first + "' (expected one of " + list + ")");
    }
  }

  double Number(const Json& j, const std::string& path) const {
    if (!j.is_number()) Expected(path, "a number", j);
    const double v = j.AsDouble();
    if (!std::isfinite(v)) Fail(path, "number too large for a double");
    return v;
  }

  int Int(const Json& j, const std::string& path) const {
    const double v = Number(j, path);
    if (v != std::floor(v)) Expected(path, "an integer", j);
    if (std::abs(v) > std::numeric_limits<int>::max()) {
      Fail(path, "integer out of range");
    }
    return static_cast<int>(v);
  }

  bool Bool(const Json& j, const std::string& path) const {
    if (j.type() != Json::Type::kBool) Expected(path, "true or false", j);
    return j.AsBool();
  }

  std::string String(const Json& j, const std::string& path) const {
    if (j.type() != Json::Type::kString) Expected(path, "a string", j);
    return j.AsString();
  }

  const Json& Array(const Json& j, const std::string& path) const {
    if (j.type() != Json::Type::kArray) Expected(path, "an array", j);
    return j;
  }

  Eigen::Vector2d Range(const Json& j, const std::string& path) const {
    if (j.type() != Json::Type::kArray || j.size() != 2) {
      Expected(path, "[min, max]", j);
    }
    return Eigen::Vector2d(Number(j[0], Index(path, 0)),
                           Number(j[1], Index(path, 1)));
  }

  std::vector<std::pair<double, std::string>> TickLabels(
      const Json& j, const std::string& path) const {
    std::vector<std::pair<double, std::string>> labels;
    for (size_t i = 0; i < Array(j, path).size(); ++i) {
      const std::string at = Index(path, i);
      const Json& pair = j[i];
      if (pair.type() != Json::Type::kArray || pair.size() != 2) {
        Expected(at, "[x, \"label\"]", pair);
      }
      labels.emplace_back(Number(pair[0], Index(at, 0)),
                          String(pair[1], Index(at, 1)));
    }
    return labels;
  }

  cv::Scalar Color(const Json& j, const std::string& path) const {
    if (j.is_number()) {
      const int index = Int(j, path);
      if (index < 0) Fail(path, "palette index must be >= 0");
      return PlotColor(index);
    }
    if (j.type() != Json::Type::kArray || j.size() != 3) {
      Expected(path, "[b, g, r] or a palette index", j);
    }
    cv::Scalar bgr;
    for (size_t c = 0; c < 3; ++c) {
      const int v = Int(j[c], Index(path, c));
      if (v < 0 || v > 255) {
        Fail(Index(path, c), "expected 0-255, got " + std::to_string(v));
      }
      bgr[static_cast<int>(c)] = v;
    }
    return bgr;
  }

  PlotSeries::Style Style(const Json& j, const std::string& path) const {
    const std::string name = String(j, path);
    if (name == "points") return PlotSeries::Style::kPoints;
    if (name == "line") return PlotSeries::Style::kLine;
    if (name == "bars") return PlotSeries::Style::kBars;
    Fail(path, "unknown style '" + name + "' (expected points, line or bars)");
  }

  // Number() without building the path unless it fails: a trajectory can
  // have 10^5 points.
  double Coordinate(const Json& j, const std::string& path, size_t point,
                    size_t axis) const {
    if (j.is_number() && std::isfinite(j.AsDouble())) return j.AsDouble();
    return Number(j, Index(Index(path, point), axis));
  }

  std::vector<Eigen::Vector2d> Points(const Json& j,
                                      const std::string& path) const {
    std::vector<Eigen::Vector2d> xy(Array(j, path).size());
    for (size_t i = 0; i < xy.size(); ++i) {
      const Json& p = j[i];
      if (p.type() != Json::Type::kArray || p.size() != 2) {
        Expected(Index(path, i), "[x, y]", p);
      }
      xy[i].x() = Coordinate(p[0], path, i, 0);
      xy[i].y() = p[1].is_null() ? std::numeric_limits<double>::quiet_NaN()
                                 : Coordinate(p[1], path, i, 1);
    }
    return xy;
  }

  PlotSeries Series(const Json& j, const std::string& path, int index) const {
    CheckKeys(j, path,
              {"label", "style", "color", "xy", "marker_size", "line_width",
               "bar_width"});
    if (!j.contains("xy")) Fail(path, "missing key 'xy'");
    PlotSeries s;
    s.color = PlotColor(index);
    for (const auto& [key, value] : j.items()) {
      const std::string at = Key(path, key);
      if (key == "label") s.label = String(value, at);
      if (key == "style") s.style = Style(value, at);
      if (key == "color") s.color = Color(value, at);
      if (key == "xy") s.xy = Points(value, at);
      if (key == "marker_size") s.marker_size_px = Number(value, at);
      if (key == "line_width") s.line_width_px = Number(value, at);
      if (key == "bar_width") s.bar_width = Number(value, at);
    }
    return s;
  }

 private:
  const std::string& source_;
};

// The plot library owns the value limits (sizes, ranges, widths); asks it,
// with a point-free copy of each series so the error can name series[i].
void CheckValues(const SpecReader& reader, const PlotSpec& spec) {
  try {
    spec.options.Check();
  } catch (const Error& e) {
    reader.Fail("", e.what());
  }
  for (size_t i = 0; i < spec.series.size(); ++i) {
    PlotSeries probe;
    probe.label = spec.series[i].label;
    probe.marker_size_px = spec.series[i].marker_size_px;
    probe.line_width_px = spec.series[i].line_width_px;
    probe.bar_width = spec.series[i].bar_width;
    try {
      const PlotFrame frame({probe}, spec.options);
    } catch (const Error& e) {
      reader.Fail(Index("series", i), e.what());
    }
  }
}

}  // namespace

PlotSpec ParsePlotSpec(const Json& json, const std::string& source_name) {
  const SpecReader reader(source_name);
  if (json.type() != Json::Type::kObject) {
    reader.Expected("", "an object at the top level", json);
  }
  reader.CheckKeys(
      json, "",
      {"title", "x_label", "y_label", "width", "height", "equal_axes", "legend",
       "x_range", "y_range", "x_tick_labels", "output", "series"});
  if (!json.contains("series")) reader.Fail("", "missing key 'series'");
  PlotSpec spec;
  PlotOptions& o = spec.options;
  for (const auto& [key, value] : json.items()) {
    if (key == "title") o.title = reader.String(value, key);
    if (key == "x_label") o.x_label = reader.String(value, key);
    if (key == "y_label") o.y_label = reader.String(value, key);
    if (key == "width") o.width_px = reader.Int(value, key);
    if (key == "height") o.height_px = reader.Int(value, key);
    if (key == "equal_axes") o.equal_axes = reader.Bool(value, key);
    if (key == "legend") o.legend = reader.Bool(value, key);
    if (key == "x_range") o.x_range = reader.Range(value, key);
    if (key == "y_range") o.y_range = reader.Range(value, key);
    if (key == "x_tick_labels") o.x_tick_labels = reader.TickLabels(value, key);
    if (key == "output") spec.output_path = reader.String(value, key);
    if (key != "series") continue;
    for (size_t i = 0; i < reader.Array(value, key).size(); ++i) {
      spec.series.push_back(
          reader.Series(value[i], Index(key, i), static_cast<int>(i)));
    }
  }
  CheckValues(reader, spec);
  return spec;
}

PlotSpec ReadPlotSpecFile(const std::string& path) {
  const std::string text = ReadTextFile(path);
  Json json;
  try {
    json = Json::Parse(text);
  } catch (const Error& e) {
    DCSLAM_THROW(path << ": " << e.what());
  }
  return ParsePlotSpec(json, path);
}

}  // namespace dcslam
