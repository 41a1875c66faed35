"""Scores sparse models against a simulated survey's truth: registration,
number of models, and whether the geometry is correct.

Geometry rule (documented in docs/compare_sfm.md): a model's geometry is
correct if, after a robust Sim3 alignment of its camera centres to the true
documentation poses (`dcslam model_comparer`, images matched by name), the
camera-position RMSE is below 2% of the patch size and no camera is off by
more than 5% of it. A pass folded onto another, or a survey merged at two
aliased places, fails both. A run's geometry is correct if its largest model
is, and that model holds at least half of the documentation images (a
correct fragment of a failed run does not count).
"""
import json
import os
import struct

from benchmark_util import truth_scalar

RMSE_FRACTION = 0.02
MAX_FRACTION = 0.05


def read_image_names(model):
    """Registered image names of a COLMAP model (images.bin or images.txt)."""
    binary = os.path.join(model, "images.bin")
    names = []
    if os.path.exists(binary):
        with open(binary, "rb") as f:
            data = f.read()
        (count,), offset = struct.unpack_from("<Q", data, 0), 8
        for _ in range(count):
            offset += 4 + 7 * 8 + 4  # id, qvec, tvec, camera id.
            end = data.index(b"\0", offset)
            names.append(data[offset:end].decode())
            offset = end + 1
            (num_points,) = struct.unpack_from("<Q", data, offset)
            offset += 8 + num_points * 24
        return names
    # Two lines per image; the second (its 2D points) may be empty.
    with open(os.path.join(model, "images.txt")) as f:
        lines = [l for l in f if not l.startswith("#")]
    return [lines[i].split()[9] for i in range(0, len(lines) - 1, 2)
            if lines[i].strip()]


def compare(dcslam, model, reference, out_prefix, run):
    """`dcslam model_comparer` of model against reference; writes
    out_prefix.json and out_prefix_positions.csv; returns the JSON. A model
    without a consistent Sim3 at the default threshold (folded, collapsed)
    is fitted loosely to still report its error, and stays unaligned."""
    out = out_prefix + ".json"
    cmd = [dcslam, "model_comparer", "--input_path", model,
           "--reference_path", reference, "--output_path", out,
           "--positions_path", out_prefix + "_positions.csv"]
    run(cmd)
    with open(out) as f:
        result = json.load(f)
    if not result["aligned"]:
        run(cmd + ["--Comparison.max_error_fraction", "0.5"])
        with open(out) as f:
            result = dict(json.load(f), aligned=False)
    return result


def score_models(dcslam, dataset, models, images, patch_m, run):
    """Registration and geometry of `models` (folders) against the truth of
    the `images` (documentation image names) of `dataset`; geometry is None
    for a dataset without groundtruth/sparse_cam2 (field data)."""
    wanted = set(images)
    reference = os.path.join(dataset, "groundtruth", "sparse_cam2")
    has_truth = os.path.isdir(reference)
    scored, union = [], set()
    for model in models:
        names = set(read_image_names(model)) & wanted
        union |= names
        entry = {"path": model, "num_registered": len(names)}
        if not has_truth:
            entry["geometry_correct"] = None
        elif len(names) >= 3:
            cmp = compare(dcslam, model, reference,
                          os.path.join(model, "vs_truth"), run)
            entry.update({k: cmp[k] for k in (
                "aligned", "position_rmse_m", "position_max_m",
                "rotation_median_deg", "scale")})
            entry["geometry_correct"] = bool(
                cmp["aligned"] and
                cmp["position_rmse_m"] < RMSE_FRACTION * patch_m and
                cmp["position_max_m"] < MAX_FRACTION * patch_m)
        else:
            entry["geometry_correct"] = False
        scored.append(entry)
    largest = max(scored, key=lambda m: m["num_registered"], default=None)
    n = len(images)
    return {
        "num_images": n,
        "num_models": len(scored),
        "num_registered": len(union),
        "registered_pct": 100.0 * len(union) / n if n else 0.0,
        "largest_model_registered": largest["num_registered"] if largest else 0,
        "largest_model_pct":
            100.0 * largest["num_registered"] / n if largest and n else 0.0,
        "largest_model_path": largest["path"] if largest else None,
        "position_rmse_m": largest.get("position_rmse_m") if largest else None,
        "position_max_m": largest.get("position_max_m") if largest else None,
        "geometry_correct": None if not has_truth else bool(
            largest and largest["geometry_correct"] and
            2 * largest["num_registered"] >= n),
        "models": scored,
    }


def patch_size(dataset):
    """The larger side of the simulated patch (groundtruth/truth.yaml), or
    None without one."""
    if not os.path.exists(os.path.join(dataset, "groundtruth", "truth.yaml")):
        return None
    value = truth_scalar(dataset, "patch_size_m")
    if value is None:
        raise SystemExit("ERROR: %s/groundtruth/truth.yaml has no "
                         "patch_size_m" % dataset)
    return max(float(v) for v in value.strip("[]").split(","))
