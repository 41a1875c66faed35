"""The comparison's figures, drawn by `dcslam plot_figure` from JSON specs
(exporters/plot/plot_spec.h): registration bars, top views of camera
positions against the truth (the paper's Fig. 3B), runtime scaling."""
import csv
import json
import os
import subprocess

LABELS = {"colmap_exhaustive": "COLMAP exhaustive",
          "colmap_sequential": "COLMAP sequential", "dcslam": "DC-SLAM"}
COLORS = {"colmap_exhaustive": [40, 40, 200], "colmap_sequential": [0, 150, 230],
          "dcslam": [180, 110, 20], "truth": [150, 150, 150]}


def plot(dcslam, spec, path):
    spec_path = os.path.splitext(path)[0] + ".json"
    with open(spec_path, "w") as f:
        json.dump(spec, f, indent=1)
    subprocess.run([dcslam, "plot_figure", "--input_path", spec_path,
                    "--output_path", path], check=True,
                   stdout=subprocess.DEVNULL)
    return path


def registration_bars(dcslam, rows, surveys, methods, path):
    """% of documentation images registered (all models) per survey and
    method, bars side by side."""
    width = 0.8 / len(methods)
    series = []
    for k, method in enumerate(methods):
        xy = []
        for i, survey in enumerate(surveys):
            for r in rows:
                if r["survey"] == survey and r["method"] == method:
                    xy.append([i + (k - (len(methods) - 1) / 2) * width,
                               r["registered_pct"]])
        series.append({"label": LABELS[method], "style": "bars",
                       "color": COLORS[method], "xy": xy,
                       "bar_width": 0.9 * width})
    # Up to 125%: headroom above the 100% bars for the legend.
    spec = {"title": "Documentation images registered (all models)",
            "y_label": "registered (%)", "y_range": [0, 125],
            "x_range": [-0.6, len(surveys) - 0.4],
            "x_tick_labels": [[i, s] for i, s in enumerate(surveys)],
            "series": series}
    return plot(dcslam, spec, path)


def _positions(row):
    model = row.get("largest_model_path")
    path = os.path.join(model, "vs_truth_positions.csv") if model else None
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def top_view(dcslam, rows, survey, path):
    """Camera positions (x, y) of each method's largest model after its
    Sim3 alignment to the truth, over the true positions."""
    series, truth = [], {}
    for row in rows:
        points = _positions(row)
        for p in points:
            truth[p["name"]] = [float(p["reference_x"]), float(p["reference_y"])]
        xy = [[float(p["aligned_x"]), float(p["aligned_y"])] for p in points]
        label = "%s (%s)" % (LABELS[row["method"]],
                             "correct" if row.get("geometry_correct")
                             else "wrong")
        series.append({"label": label, "style": "points",
                       "color": COLORS[row["method"]], "xy": xy,
                       "marker_size": 4})
    series.insert(0, {"label": "truth", "style": "points",
                      "color": COLORS["truth"], "marker_size": 9,
                      "xy": [truth[k] for k in sorted(truth)]})
    spec = {"title": "%s: largest model's cameras, aligned to the truth" %
            survey, "x_label": "x (m)", "y_label": "y (m)",
            "equal_axes": True, "width": 900, "height": 800,
            "series": series}
    return plot(dcslam, spec, path)


def scaling_curve(dcslam, curves, path):
    """Wall time against the number of documentation images; extrapolated
    points as separate, open-marker series."""
    series = []
    for method in sorted(curves):
        measured = [[n, t] for n, t, extra in curves[method] if not extra]
        extrapolated = [[n, t] for n, t, extra in curves[method] if extra]
        series.append({"label": LABELS[method], "style": "line",
                       "color": COLORS[method], "xy": sorted(measured)})
        if extrapolated:
            series.append({"label": LABELS[method] + " (extrapolated)",
                           "style": "points", "color": COLORS[method],
                           "marker_size": 7,
                           "xy": sorted(measured[-1:] + extrapolated)})
    spec = {"title": "Runtime against sequence length",
            "x_label": "documentation images", "y_label": "wall time (s)",
            "series": series}
    return plot(dcslam, spec, path)
