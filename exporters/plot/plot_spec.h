// Figures described as JSON, so the benchmark scripts (Python without a
// plotting library) can have RenderPlot draw them.
//
// Spec format. This comment is the reference; the parser rejects anything
// it does not describe.
//
//   {
//     "title": "Registered images", "x_label": "dataset", "y_label": "[%]",
//     "width": 900, "height": 700,
//     "equal_axes": false, "legend": true,
//     "x_range": [0, 10], "y_range": [0, 5],
//     "x_tick_labels": [[0, "lawn 1"], [1, "marsh 1"]],
//     "output": "registered.png",
//     "series": [
//       {"label": "COLMAP", "style": "bars", "color": [180, 119, 31],
//        "xy": [[0, 93.5], [1, null]], "marker_size": 5, "line_width": 2}
//     ]
//   }
//
// Top level (an object):
//   title, x_label, y_label  strings; default empty (not drawn).
//   width, height            integers, pixels; default 900 x 700.
//   equal_axes, legend       bools; default false and true.
//   x_range, y_range         [min, max] numbers; default: the data's extent.
//   x_tick_labels            [[x, "text"], ...]; replace the numeric x ticks.
//   output                   string, copied to PlotSpec::output_path as is
//                            (the caller decides what it is relative to).
//   series                   the only required key: an array of objects.
// Each series:
//   xy           required array of [x, y] number pairs (may be empty). A y of
//                null becomes NaN: not drawn, and a line breaks there.
//   label        string; default empty (not in the legend).
//   style        "points" (default), "line" or "bars".
//   color        [b, g, r] integers in 0-255, or an integer palette index
//                >= 0 for PlotColor(index); default PlotColor(series index).
//   marker_size  number, marker diameter in pixels (points); default 5.
//   line_width   number, pixels (lines); default 2.
//   bar_width    number, data units (bars); default 0: from the x spacing.
//
// Numbers must be finite; integers may be written as 900 or 900.0. Unknown
// keys, wrong types and out-of-range values throw dcslam::Error naming the
// source and the JSON path, e.g. "spec.json: series[2].xy[5]: expected
// [x, y], got an array of 3". Then the values are checked as RenderPlot
// would check them (PlotOptions::Check and the series limits).
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/util/json.h"
#include "exporters/plot/plot.h"

namespace dcslam {

struct PlotSpec {
  std::vector<PlotSeries> series;
  PlotOptions options;
  std::string output_path;  // the optional "output" key; empty if absent
};

// Parses a spec (format above). `source_name` starts every error message.
PlotSpec ParsePlotSpec(const Json& json, const std::string& source_name);

// Reads and parses a spec file; errors (unreadable file, JSON syntax, bad
// spec) name the path.
PlotSpec ReadPlotSpecFile(const std::string& path);

}  // namespace dcslam
