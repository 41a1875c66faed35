"""Runtime against sequence length: each method on the first part of a
survey (0.25x, 0.5x, 1x of its duration), then beyond 1x extrapolated from
the measured steps: COLMAP's matching from its time per image pair (all
pairs for exhaustive, a window plus quadratic offsets per image for
sequential), extraction and
DC-SLAM linearly per image, COLMAP's mapper linearly per image (a lower
bound: incremental mapping grows faster)."""
import math
import os
import shutil


def _rows(path):
    with open(path) as f:
        return [l for l in f if l.strip()]


def crop_dataset(dataset, fraction, out):
    """The first `fraction` of the survey's duration as a dataset at `out`
    (data.csv files cut, images linked, sensors and gcp.csv copied, no
    ground truth). Reused if there."""
    if os.path.exists(os.path.join(out, "cam2", "data.csv")):
        return out
    # Each camera keeps the first `fraction` of its own time span: the
    # documentation camera has its own clock.
    def span(cam):
        times = [int(l.split(",")[0]) for l in
                 _rows(os.path.join(dataset, cam, "data.csv"))
                 if not l.startswith("#")]
        return min(times), max(times)
    for cam in ("cam0", "cam1", "cam2"):
        src = os.path.join(dataset, cam)
        if not os.path.isdir(src):
            continue
        dst = os.path.join(out, cam)
        os.makedirs(dst, exist_ok=True)
        shutil.copyfile(os.path.join(src, "sensor.yaml"),
                        os.path.join(dst, "sensor.yaml"))
        link = os.path.join(dst, "data")
        if not os.path.exists(link):
            os.symlink(os.path.abspath(os.path.join(src, "data")), link)
        first, last = span("cam0" if cam == "cam1" else cam)
        end = first + fraction * (last - first)
        kept = [l for l in _rows(os.path.join(src, "data.csv"))
                if l.startswith("#") or int(l.split(",")[0]) <= end]
        with open(os.path.join(dst, "data.csv"), "w") as f:
            f.writelines(kept)
    if os.path.exists(os.path.join(dataset, "gcp.csv")):
        shutil.copyfile(os.path.join(dataset, "gcp.csv"),
                        os.path.join(out, "gcp.csv"))
    return out


def _step(row, name):
    return row["steps"].get(name, {}).get("wall_s", 0.0)


def extrapolate(row, factor, sequential_overlap=10):
    """Estimated wall time of `row`'s method on `factor` times its images,
    from its measured steps (see the module comment)."""
    n = row["num_images"]
    m = factor * n
    if row["method"] == "dcslam":
        return row["wall_time_s"] * factor
    extraction = _step(row, "feature_extractor") * factor
    mapper = _step(row, "mapper") * factor
    if row["method"] == "colmap_exhaustive":
        pairs, new_pairs = n * (n - 1) / 2, m * (m - 1) / 2
    else:
        # COLMAP 3.8's default: the next `overlap` images plus the ones at
        # quadratic offsets (SequentialMatching.quadratic_overlap 1).
        def seq_pairs(k):
            return k * (min(sequential_overlap, k - 1) + math.log2(max(k, 2)))
        pairs, new_pairs = seq_pairs(n), seq_pairs(m)
    matching = _step(row, "matcher") / max(pairs, 1) * new_pairs
    return extraction + matching + mapper


def scaling_points(rows_by_fraction, factors):
    """{method: [(num_images, wall_s, extrapolated)]} from measured rows
    per fraction and extrapolations of the largest measured run."""
    curves = {}
    for fraction in sorted(rows_by_fraction):
        for row in rows_by_fraction[fraction]:
            if row["wall_time_s"] is None:  # Failed.
                continue
            curves.setdefault(row["method"], []).append(
                (row["num_images"], row["wall_time_s"], False))
    top = rows_by_fraction[max(rows_by_fraction)]
    for row in top:
        if row["wall_time_s"] is None:
            continue
        for factor in factors:
            curves[row["method"]].append(
                (factor * row["num_images"], extrapolate(row, factor), True))
    return curves
